// Implementation of the PGM and PNG readers and writers.
#include "worlds/image_io.h"

#include <algorithm>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>

#include <png.h>

#include "worlds/errors.h"
#include "worlds/image_magick.h"

namespace aplnav {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { if (f) std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

// Where an image's bytes come from: a file read in pieces, or bytes in memory. size() is known up front
// so that a header can be checked against what the source can hold before memory is taken for it.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  // Up to n bytes into out; fewer only at the end.
  virtual std::size_t read(std::uint8_t* out, std::size_t n) = 0;
  virtual std::uint64_t size() const = 0;
};

class FileSource : public ByteSource {
 public:
  explicit FileSource(const std::string& path) : file_(std::fopen(path.c_str(), "rb")) {
    if (!file_) throw InputError(path + ": cannot open image file (missing or unreadable)");
    std::error_code ec;
    const std::uintmax_t n = std::filesystem::file_size(path, ec);
    size_ = ec ? 0 : n;
  }
  std::size_t read(std::uint8_t* out, std::size_t n) override { return std::fread(out, 1, n, file_.get()); }
  std::uint64_t size() const override { return size_; }

 private:
  FilePtr file_;
  std::uint64_t size_ = 0;
};

class MemorySource : public ByteSource {
 public:
  MemorySource(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::size_t read(std::uint8_t* out, std::size_t n) override {
    const std::size_t k = std::min(n, size_ - pos_);
    if (k) std::memcpy(out, data_ + pos_, k);
    pos_ += k;
    return k;
  }
  std::uint64_t size() const override { return size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// PGM header tokens are separated by whitespace, and '#' starts a comment to the end of the line. The
// raster is read a row at a time through a small buffer, so that a load holds no copy of the file.
class PgmReader {
 public:
  PgmReader(const std::string& path, ByteSource& source) : path_(path), source_(source) {}

  void read(const ImageStart& start, const ImageRow& emit) {
    const std::string magic = token("magic number");
    if (magic != "P2" && magic != "P5") {
      throw InputError(path_ + ": unsupported PGM variant '" + magic + "'; expected P2 or P5");
    }
    const long width = number("width");
    const long height = number("height");
    const long maxval = number("maxval");
    if (width <= 0 || height <= 0 || width > 100000 || height > 100000) {
      throw InputError(path_ + ": PGM size " + std::to_string(width) + " x " + std::to_string(height) +
                       " is not a valid image size");
    }
    if (width * height > kMaxImagePixels) {
      throw InputError(path_ + ": PGM of " + std::to_string(width) + " x " + std::to_string(height) +
                       " pixels exceeds the " + std::to_string(kMaxImagePixels / 1000000) +
                       " million pixels a map image may have");
    }
    if (maxval <= 0 || maxval > 65535) {
      throw InputError(path_ + ": PGM maxval " + std::to_string(maxval) + " is outside 1..65535");
    }
    const std::size_t w = static_cast<std::size_t>(width);
    const std::size_t count = w * static_cast<std::size_t>(height);
    // the file must hold the raster before memory is taken for it: a header may declare any size
    if (magic == "P5") {
      // exactly one whitespace byte separates the header from the raster
      get();
      const std::size_t bytes_per = maxval > 255 ? 2 : 1;
      const std::size_t needed = count * bytes_per;
      const std::uint64_t have = remaining();
      if (have < needed) {
        throw InputError(path_ + ": PGM is truncated: " + std::to_string(width) + " x " +
                         std::to_string(height) + " needs " + std::to_string(needed) +
                         " bytes of pixel data, the file has " + std::to_string(have));
      }
      start(ImageHeader{static_cast<int>(width), static_cast<int>(height), 1, false});
      std::vector<std::uint8_t> raw(w * bytes_per), row(w);
      for (long y = 0; y < height; ++y) {
        if (read_bytes(raw.data(), raw.size()) != raw.size()) {
          throw InputError(path_ + ": PGM is truncated: it ends in row " + std::to_string(y + 1) + " of " +
                           std::to_string(height));
        }
        for (std::size_t i = 0; i < w; ++i) {
          long v = bytes_per == 1 ? raw[i] : (static_cast<long>(raw[2 * i]) << 8) | raw[2 * i + 1];
          if (v > maxval) v = maxval;
          row[i] = static_cast<std::uint8_t>(maxval == 255 ? v : v * 255 / maxval);
        }
        emit(static_cast<int>(y), row.data());
      }
    } else {
      // a plain (P2) value takes at least one byte
      const std::uint64_t have = remaining();
      if (have < count) {
        throw InputError(path_ + ": PGM is truncated: " + std::to_string(width) + " x " + std::to_string(height) +
                         " needs " + std::to_string(count) + " pixel values, the file has only " +
                         std::to_string(have) + " bytes after its header");
      }
      start(ImageHeader{static_cast<int>(width), static_cast<int>(height), 1, false});
      std::vector<std::uint8_t> row(w);
      std::size_t i = 0;
      for (long y = 0; y < height; ++y) {
        for (std::size_t x = 0; x < w; ++x, ++i) {
          skip_space();
          if (peek() < 0) {
            throw InputError(path_ + ": PGM is truncated: expected " + std::to_string(count) +
                             " pixel values, found " + std::to_string(i));
          }
          const long v = number("pixel value");
          if (v > maxval) {
            throw InputError(path_ + ": PGM pixel " + std::to_string(i + 1) + " has value " +
                             std::to_string(v) + " above maxval " + std::to_string(maxval));
          }
          row[x] = static_cast<std::uint8_t>(maxval == 255 ? v : v * 255 / maxval);
        }
        emit(static_cast<int>(y), row.data());
      }
    }
  }

 private:
  // the next byte, or -1 at the end
  int peek() {
    if (next_ == end_) {
      end_ = source_.read(buffer_, sizeof buffer_);
      next_ = 0;
      if (end_ == 0) return -1;
    }
    return buffer_[next_];
  }
  int get() {
    const int c = peek();
    if (c >= 0) {
      ++next_;
      ++consumed_;
    }
    return c;
  }
  std::uint64_t remaining() const { return source_.size() > consumed_ ? source_.size() - consumed_ : 0; }
  std::size_t read_bytes(std::uint8_t* out, std::size_t n) {
    std::size_t got = 0;
    while (got < n) {
      if (next_ == end_ && peek() < 0) break;
      const std::size_t k = std::min(n - got, end_ - next_);
      std::memcpy(out + got, buffer_ + next_, k);
      next_ += k;
      consumed_ += k;
      got += k;
    }
    return got;
  }

  void skip_space() {
    for (int c = peek(); c >= 0; c = peek()) {
      if (c == '#') {
        while (peek() >= 0 && peek() != '\n') get();
      } else if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f') {
        get();
      } else {
        break;
      }
    }
  }

  std::string token(const char* what) {
    skip_space();
    std::string out;
    // no number of ours has 20 digits: a longer token is cut there and refused as it is
    for (int c = peek(); c >= 0 && !std::isspace(c) && c != '#' && out.size() < 24; c = peek()) {
      out.push_back(static_cast<char>(get()));
    }
    if (out.empty()) throw InputError(path_ + ": PGM header is truncated before its " + std::string(what));
    return out;
  }

  long number(const char* what) {
    const std::string t = token(what);
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (*end != '\0' || v < 0 || errno == ERANGE) {
      throw InputError(path_ + ": PGM " + std::string(what) + " '" + t + "' is not a non-negative integer");
    }
    return v;
  }

  std::string path_;
  ByteSource& source_;
  std::uint8_t buffer_[65536];
  std::size_t next_ = 0, end_ = 0;
  std::uint64_t consumed_ = 0;
};

struct PngRead {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngRead() { png_destroy_read_struct(&png, &info, nullptr); }
};

void read_png(const std::string& path, ByteSource& source, MapConvention convention, const ImageStart& start,
              const ImageRow& emit, const PixelReducer& reduce = nullptr) {
  PngRead r;
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  r.info = r.png ? png_create_info_struct(r.png) : nullptr;
  if (!r.png || !r.info) throw InputError(path + ": cannot initialise the PNG reader");
  png_structp png = r.png;
  png_infop info = r.info;
  // libpng reports errors by longjmp; the message is kept by a custom error handler
  static thread_local char png_message[256];
  png_message[0] = '\0';
  png_set_error_fn(png, nullptr,
                   [](png_structp p, png_const_charp msg) {
                     std::snprintf(png_message, sizeof(png_message), "%s", msg);
                     png_longjmp(p, 1);
                   },
                   [](png_structp, png_const_charp) {});
  // every object a longjmp may leave is made before setjmp, so that it is destroyed on the way out
  std::vector<std::uint8_t> pixels;
  std::vector<std::uint8_t> reduced;
  std::vector<png_bytep> rows;
  ImageHeader header;
  if (setjmp(png_jmpbuf(png))) {
    throw InputError(path + ": cannot read PNG (truncated or corrupt): " + std::string(png_message));
  }
  png_set_read_fn(png, &source, [](png_structp p, png_bytep out, png_size_t n) {
    if (static_cast<ByteSource*>(png_get_io_ptr(p))->read(out, n) != n) png_error(p, "the file ends early");
  });
  png_set_user_limits(png, 100000, 100000);  // as the PGM reader's limit
  png_read_info(png, info);
  {
    // Deflate packs at most 1032 raw bytes into one byte, so a file of n bytes decodes to at most about
    // 1032 n bytes of raster (one filter byte per row included): a header that declares more is
    // refused before memory is taken for it (a 100000 x 100000 header with 10 bytes of data would
    // otherwise allocate 10 GB before libpng found the data missing).
    const std::size_t w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    const std::size_t raw = h * (png_get_rowbytes(png, info) + 1);
    const std::uint64_t size = source.size();
    if (static_cast<long long>(w) * static_cast<long long>(h) > kMaxImagePixels) {
      throw InputError(path + ": PNG of " + std::to_string(w) + " x " + std::to_string(h) + " pixels exceeds the " +
                       std::to_string(kMaxImagePixels / 1000000) + " million pixels a map image may have");
    }
    if (raw > 1032 * size + 65536) {
      throw InputError(path + ": PNG is truncated or corrupt: its header declares " + std::to_string(w) + " x " +
                       std::to_string(h) + " pixels (" + std::to_string(raw) + " bytes of raster), more than a " +
                       std::to_string(size) + "-byte file can hold");
    }
  }
  // present the samples as map_server's image loader (SDL_image) sees them, without gamma processing:
  // palette images keep their palette indices, grey+alpha becomes RGBA, tRNS adds no alpha channel,
  // 16-bit samples are reduced to 8; grey below 8 bits is scaled to 0..255 (map_server would see the
  // raw 0..1 samples there and call every cell occupied, which no map author intends)
  const int color_type = png_get_color_type(png, info);
  const int bit_depth = png_get_bit_depth(png, info);
  if (convention == MapConvention::kNav2) {
    // GraphicsMagick (Nav2) sees a palette image's colours and a tRNS chunk as an alpha channel
    const bool trns = png_get_valid(png, info, PNG_INFO_tRNS) != 0;
    if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (trns) png_set_tRNS_to_alpha(png);
    if (color_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (color_type == PNG_COLOR_TYPE_GRAY_ALPHA || (color_type == PNG_COLOR_TYPE_GRAY && trns)) png_set_gray_to_rgb(png);
  } else {
    if (color_type == PNG_COLOR_TYPE_PALETTE && bit_depth < 8) png_set_packing(png);
    if (color_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (color_type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  }
  if (bit_depth == 16) png_set_strip_16(png);
  const bool interlaced = png_get_interlace_type(png, info) != PNG_INTERLACE_NONE;
  // with a reducer, the seven Adam7 sub-images are read as they are stored and each pixel reduced on
  // arrival; otherwise libpng combines the passes into whole rows
  const bool by_pass = interlaced && reduce;
  const int passes = by_pass ? PNG_INTERLACE_ADAM7_PASSES : png_set_interlace_handling(png);
  png_read_update_info(png, info);
  header.width = static_cast<int>(png_get_image_width(png, info));
  header.height = static_cast<int>(png_get_image_height(png, info));
  header.channels = png_get_channels(png, info);
  header.has_alpha = header.channels == 2 || header.channels == 4;
  const std::size_t row_bytes = static_cast<std::size_t>(header.width) * header.channels;
  header.reduced = by_pass;
  start(header);
  if (by_pass) {
    // Adam7's passes 1 to 6 hold the even rows, pass 7 the odd ones whole: the even rows are kept at
    // one byte a pixel until pass 6 has completed them, each odd row is emitted as it arrives (with the
    // even row above it first), so the image costs half a byte a pixel
    pixels.resize(row_bytes);
    const png_uint_32 w = static_cast<png_uint_32>(header.width), h = static_cast<png_uint_32>(header.height);
    std::vector<std::uint8_t>& even = reduced;
    even.resize(static_cast<std::size_t>(w) * ((h + 1) / 2));
    std::vector<std::uint8_t> odd(w);
    png_uint_32 emitted = 0;  // rows emitted so far, from the top
    for (int pass = 0; pass < PNG_INTERLACE_ADAM7_PASSES; ++pass) {
      const png_uint_32 cols = PNG_PASS_COLS(w, pass), rows_in_pass = PNG_PASS_ROWS(h, pass);
      if (cols == 0 || rows_in_pass == 0) continue;  // libpng skips an empty pass
      for (png_uint_32 r = 0; r < rows_in_pass; ++r) {
        png_read_row(png, pixels.data(), nullptr);
        const png_uint_32 y = PNG_ROW_FROM_PASS_ROW(r, pass);
        std::uint8_t* out = y % 2 == 0 ? even.data() + static_cast<std::size_t>(y / 2) * w : odd.data();
        for (png_uint_32 c = 0; c < cols; ++c) {
          out[PNG_COL_FROM_PASS_COL(c, pass)] = reduce(pixels.data() + static_cast<std::size_t>(c) * header.channels);
        }
        if (y % 2 == 1) {
          // pass 7: the row above is complete since pass 6, and this one now
          emit(static_cast<int>(y - 1), even.data() + static_cast<std::size_t>((y - 1) / 2) * w);
          emit(static_cast<int>(y), odd.data());
          emitted = y + 1;
        }
      }
    }
    // an image of one row, or of an odd number of rows, ends with an even row
    for (png_uint_32 y = emitted; y < h; y += 2) emit(static_cast<int>(y), even.data() + static_cast<std::size_t>(y / 2) * w);
  } else if (passes == 1) {
    // one row at a time
    pixels.resize(row_bytes);
    for (int y = 0; y < header.height; ++y) {
      png_read_row(png, pixels.data(), nullptr);
      emit(y, pixels.data());
    }
  } else {
    // an interlaced image is complete only after its last pass: decoded whole
    pixels.resize(row_bytes * header.height);
    rows.resize(header.height);
    for (int y = 0; y < header.height; ++y) rows[y] = pixels.data() + static_cast<std::size_t>(y) * row_bytes;
    png_read_image(png, rows.data());
    for (int y = 0; y < header.height; ++y) emit(y, rows[y]);
  }
  png_read_end(png, nullptr);
}

// An Image collecting the rows of a reader.
struct ImageCollector {
  Image image;
  ImageStart start() {
    return [this](const ImageHeader& h) {
      image.width = h.width;
      image.height = h.height;
      image.channels = h.channels;
      image.has_alpha = h.has_alpha;
      image.pixels.resize(static_cast<std::size_t>(h.width) * h.height * h.channels);
    };
  }
  ImageRow row() {
    return [this](int y, const std::uint8_t* p) {
      const std::size_t n = static_cast<std::size_t>(image.width) * image.channels;
      std::memcpy(image.pixels.data() + static_cast<std::size_t>(y) * n, p, n);
    };
  }
};

bool is_png(const std::uint8_t* magic, std::size_t got) { return got >= 8 && png_sig_cmp(magic, 0, 8) == 0; }
bool is_pgm(const std::uint8_t* magic, std::size_t got) {
  return got >= 2 && magic[0] == 'P' && (magic[1] == '2' || magic[1] == '5');
}

}  // namespace

void read_image_rows(const std::string& path, MapConvention convention, const ImageStart& start,
                     const ImageRow& row, const PixelReducer& reduce) {
  std::uint8_t magic[8] = {0};
  std::size_t got = 0;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open image file (missing or unreadable)");
    in.read(reinterpret_cast<char*>(magic), 8);
    got = static_cast<std::size_t>(in.gcount());
  }
  if (is_png(magic, got) || is_pgm(magic, got)) {
    FileSource source(path);
    if (is_png(magic, got)) {
      read_png(path, source, convention, start, row, reduce);
    } else {
      PgmReader(path, source).read(start, row);
    }
    return;
  }
  if (got == 0) throw InputError(path + ": image file is empty");
  const Image image = read_image_magick(path);
  start(ImageHeader{image.width, image.height, image.channels, image.has_alpha});
  for (int y = 0; y < image.height; ++y) row(y, image.pixel(0, y));
}

Image read_image(const std::string& path, MapConvention convention) {
  ImageCollector c;
  read_image_rows(path, convention, c.start(), c.row());
  return std::move(c.image);
}

void decode_image_rows(const std::uint8_t* data, std::size_t size, const std::string& name, MapConvention convention,
                       const ImageStart& start, const ImageRow& row) {
  MemorySource source(data, size);
  if (is_png(data, size)) {
    read_png(name, source, convention, start, row);
  } else if (is_pgm(data, size)) {
    PgmReader(name, source).read(start, row);
  } else if (size == 0) {
    throw InputError(name + ": image file is empty");
  } else {
    throw InputError(name + ": not a PGM or PNG image (only those two are read from memory)");
  }
}

Image decode_image(const std::uint8_t* data, std::size_t size, const std::string& name, MapConvention convention) {
  ImageCollector c;
  decode_image_rows(data, size, name, convention, c.start(), c.row());
  return std::move(c.image);
}

void write_pgm(const std::string& path, int width, int height, const std::vector<std::uint8_t>& grey,
               const std::string& comment) {
  APLNAV_DEMAND(grey.size() == static_cast<std::size_t>(width) * height);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path + ": cannot write file");
  out << "P5\n";
  if (!comment.empty()) out << "# " << comment << "\n";
  out << width << " " << height << "\n255\n";
  out.write(reinterpret_cast<const char*>(grey.data()), static_cast<std::streamsize>(grey.size()));
  if (!out) throw InputError(path + ": write failed");
}

std::vector<std::uint8_t> encode_png(int width, int height, int channels, const std::vector<std::uint8_t>& pixels) {
  APLNAV_DEMAND(channels == 1 || channels == 3 || channels == 4);
  APLNAV_DEMAND(width > 0 && height > 0);
  APLNAV_DEMAND(pixels.size() == static_cast<std::size_t>(width) * height * channels);
  std::vector<std::uint8_t> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    APLNAV_FAIL("cannot initialise the PNG writer (out of memory?)");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    APLNAV_FAIL("PNG encoding failed (out of memory?)");
  }
  const auto append = [](png_structp p, png_bytep data, png_size_t n) {
    auto* bytes = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(p));
    bytes->insert(bytes->end(), data, data + n);
  };
  // a flush callback of our own: libpng's default would take the vector for a FILE
  png_set_write_fn(png, &out, append, [](png_structp) {});
  const int type = channels == 1 ? PNG_COLOR_TYPE_GRAY : channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA;
  png_set_IHDR(png, info, width, height, 8, type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  // fast compression: pictures are written often and read by people, not archived. Measured on the
  // study's 1280 x 720 query images: level 1 with the Up filter takes as long as with Sub (about 5 ms)
  // and makes files a third smaller (32 instead of 48 kB); no filter, Z_RLE or a higher level gained
  // no time.
  png_set_compression_level(png, 1);
  png_set_filter(png, 0, PNG_FILTER_UP);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) {
    png_write_row(png, const_cast<png_bytep>(pixels.data() + static_cast<std::size_t>(y) * width * channels));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

void write_png(const std::string& path, int width, int height, int channels,
               const std::vector<std::uint8_t>& pixels) {
  const std::vector<std::uint8_t> bytes = encode_png(width, height, channels, pixels);
  FilePtr file(std::fopen(path.c_str(), "wb"));
  if (!file) throw InputError(path + ": cannot write file");
  if (std::fwrite(bytes.data(), 1, bytes.size(), file.get()) != bytes.size() || std::fflush(file.get()) != 0) {
    throw InputError(path + ": PNG write failed (" + std::strerror(errno) + ")");
  }
}

}  // namespace aplnav
