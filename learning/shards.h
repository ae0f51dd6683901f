// Studies and comparisons in shards (`--shard I/N`), merged to the single-machine result (`aplnav
// study merge`, `aplnav compare merge`).
//
// A shard runs the units Shard::has() gives it (participants of a study; (seed, participant, arm)
// sessions of a comparison) into its own folder: their logs and rules as the whole run writes them,
// its rows (participants.csv or arms.csv, for people to read), and shard.json, the manifest:
//   {"format": "aplnav-shard/1", "kind": "study" | "compare", "config": {...}, "shard": I, "of": N,
//    "units": [the log files of its sessions, relative to the folder]}
// "config" holds every option that decides a result (not --jobs, --out, --resume or the shard), so two
// shards of one run have equal configs. The merge checks that every shard has the same config and N,
// that each shard index appears once and every unit of the whole run exactly once, copies the logs
// and rules into the output folder and reads every session back from its log (each must have ended),
// as `--resume` reads an ended session. The table, CSVs and plots are then made by the same code as
// the single-machine run, from the same numbers: the logs keep every value exactly (participants.csv
// rounds to six decimals), so the files are byte for byte those of the single-machine run (tested).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "learning/compare.h"
#include "learning/study.h"

namespace aplnav::learning {

// The options that decide a study's results, and back.
// @throws InputError (from_config) for a config that is not a study's.
nlohmann::json study_config_json(const StudyOptions& options);
StudyOptions study_options_from_config(const nlohmann::json& config);
// The same for a comparison.
nlohmann::json compare_config_json(const CompareOptions& options);
CompareOptions compare_options_from_config(const nlohmann::json& config);

// Writes out_dir/shard.json for a study shard that ran the participants `indices` (0-based).
void write_study_shard_manifest(const StudyOptions& options, const std::vector<int>& indices);
// The same for a comparison shard; `units` are its sessions' log files relative to out_dir.
void write_compare_shard_manifest(const CompareOptions& options, const std::vector<std::string>& units);

// Merges study shards into out_dir and writes the whole study's files (as run_study does); `jobs`
// threads read the logs back, `plots` as run_study.
// @throws InputError naming the shard folder and what is wrong: no manifest, another configuration or
//   kind, a shard index twice, a participant missing or in two shards, a session that has not ended.
StudyResult merge_study(const std::string& out_dir, const std::vector<std::string>& shard_dirs, int jobs,
                        bool plots, const std::function<void(const std::string&)>& progress = {});
// The same for comparison shards (as run_compare).
CompareResult merge_compare(const std::string& out_dir, const std::vector<std::string>& shard_dirs, int jobs,
                            bool plots, const std::function<void(const std::string&)>& progress = {});

}  // namespace aplnav::learning
