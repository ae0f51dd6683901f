"""Reading an export of `aplnav study export` into pandas, typed by its codebook.

Every CSV file of an export is described column by column in codebook.csv (file, column, type,
unit, levels, description). read_table() reads a file with the types the codebook gives:

    text       str, kept exactly as written (ids such as "007" and 64-bit seeds stay strings)
    integer    pandas' nullable Int64
    number     float (an empty field is NaN)
    boolean    nullable Int64 holding 0 or 1
    category   str (the levels are listed in the codebook)
    timestamp  str in ISO 8601 UTC; pandas.to_datetime(..., utc=True) parses it

A missing value is an empty field everywhere. Only empty fields are read as missing: pandas' default
also takes "NA", "null" or "nan" for missing, which a participant id or a reason may well be.

    import aplnav_export
    answers = aplnav_export.read_table("study-export", "answers.csv")
    participants = aplnav_export.read_table("study-export", "conditions/paper/participants.csv")

In R the same is read.csv(file, colClasses = ..., na.strings = "") with "character" for text,
category and timestamp columns, "integer" for integer and boolean, "numeric" for number (see
r_col_classes()).
"""

import csv
import os

import pandas as pd

_DTYPES = {
    "text": str,
    "category": str,
    "timestamp": str,
    "integer": "Int64",
    "boolean": "Int64",
    "number": float,
}


def read_codebook(folder):
    """codebook.csv of an export as a DataFrame of strings."""
    return pd.read_csv(os.path.join(folder, "codebook.csv"), dtype=str, keep_default_na=False)


def codebook_key(file):
    """The codebook's name of an exported file: per-condition files share one entry."""
    parts = file.replace(os.sep, "/").split("/")
    if len(parts) == 3 and parts[0] == "conditions":
        return "conditions/<name>/" + parts[2]
    return file


def column_types(folder, file):
    """{column: codebook type} of one exported file."""
    book = read_codebook(folder)
    rows = book[(book["file"] == codebook_key(file)) & (book["questionnaire"].eq("") | book["file"].ne("questionnaires.csv"))]
    return dict(zip(rows["column"], rows["type"]))


def read_table(folder, file):
    """One exported CSV file as a DataFrame typed by the codebook.

    Raises ValueError if the file has a column the codebook does not describe.
    """
    path = os.path.join(folder, file)
    with open(path, newline="", encoding="utf-8") as f:
        header = next(csv.reader(f))
    types = column_types(folder, file)
    unknown = [c for c in header if c not in types]
    if unknown:
        raise ValueError(f"{path}: columns without a codebook row: {', '.join(unknown)}")
    dtype = {c: _DTYPES[types[c]] for c in header}
    return pd.read_csv(path, dtype=dtype, keep_default_na=False, na_values={c: [""] for c in header})


def r_col_classes(folder, file):
    """The colClasses vector for R's read.csv of one exported file, as R source text."""
    classes = {"text": "character", "category": "character", "timestamp": "character",
               "integer": "integer", "boolean": "integer", "number": "numeric"}
    types = column_types(folder, file)
    return "c(" + ", ".join(f'{c} = "{classes[t]}"' for c, t in types.items()) + ")"
