// .npy reading/writing (NumPy format 1.0/2.0/3.0, 2-D little-endian float
// arrays in C order) and the "npy" describer that imports descriptors.
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "robohop/core/error.h"
#include "robohop/description/describer.h"
#include "robohop/description/describers_internal.h"

namespace robohop {
namespace {

static_assert(std::endian::native == std::endian::little, "npy I/O assumes a little-endian host");

constexpr char kMagic[] = "\x93NUMPY";

struct NpyHeader {
  std::string descr;
  bool fortran_order = false;
  std::vector<long long> shape;
  bool has_descr = false, has_fortran = false, has_shape = false;
};

// Parses the header's Python dict literal, e.g.
// {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }
class HeaderParser {
 public:
  HeaderParser(const std::string& text, const std::string& path) : s_(text), path_(path) {}

  NpyHeader Parse() {
    NpyHeader h;
    Expect('{');
    while (true) {
      SkipSpace();
      if (Peek() == '}') break;
      const std::string key = String();
      Expect(':');
      SkipSpace();
      if (key == "descr") {
        h.descr = String();
        h.has_descr = true;
      } else if (key == "fortran_order") {
        h.fortran_order = Bool();
        h.has_fortran = true;
      } else if (key == "shape") {
        h.shape = Tuple();
        h.has_shape = true;
      } else {
        Fail("unknown header key '" + key + "'");
      }
      SkipSpace();
      if (Peek() == ',') ++i_;
    }
    Require(h.has_descr && h.has_fortran && h.has_shape,
            "npy: '" + path_ + "': header lacks 'descr', 'fortran_order' or 'shape'");
    return h;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) {
    throw Error("npy: '" + path_ + "': malformed header (" + what + ")");
  }
  void SkipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  char Peek() {
    if (i_ >= s_.size()) Fail("unexpected end");
    return s_[i_];
  }
  void Expect(char c) {
    SkipSpace();
    if (Peek() != c) Fail(std::string("expected '") + c + "'");
    ++i_;
  }
  std::string String() {
    SkipSpace();
    const char q = Peek();
    if (q != '\'' && q != '"') Fail("expected a string");
    const std::size_t end = s_.find(q, i_ + 1);
    if (end == std::string::npos) Fail("unterminated string");
    std::string out = s_.substr(i_ + 1, end - i_ - 1);
    i_ = end + 1;
    return out;
  }
  bool Bool() {
    if (s_.compare(i_, 4, "True") == 0) return i_ += 4, true;
    if (s_.compare(i_, 5, "False") == 0) return i_ += 5, false;
    Fail("expected True or False");
  }
  std::vector<long long> Tuple() {
    Expect('(');
    std::vector<long long> out;
    while (true) {
      SkipSpace();
      if (Peek() == ')') break;
      if (!std::isdigit(static_cast<unsigned char>(Peek()))) Fail("expected a dimension");
      long long v = 0;
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) {
        v = v * 10 + (s_[i_++] - '0');
        if (v > (1LL << 40)) Fail("dimension too large");
      }
      out.push_back(v);
      SkipSpace();
      if (Peek() == ',') ++i_;
    }
    ++i_;
    return out;
  }

  const std::string& s_;
  const std::string& path_;
  std::size_t i_ = 0;
};

}  // namespace

Matrix ReadNpy(const std::string& path, const InputLimits& limits) {
  RequireValid(limits, "npy: '" + path + "'");
  std::error_code ec;
  Require(std::filesystem::is_regular_file(path, ec), "npy: file '" + path + "' does not exist");
  const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
  Require(!ec, "npy: cannot read the size of '" + path + "': " + ec.message());
  std::ifstream in(path, std::ios::binary);
  Require(static_cast<bool>(in), "npy: cannot open '" + path + "'");
  char pre[8];
  in.read(pre, 8);
  Require(in.gcount() == 8 && std::memcmp(pre, kMagic, 6) == 0,
          "npy: '" + path + "' is not a .npy file (bad magic)");
  const int major = static_cast<unsigned char>(pre[6]);
  Require(major >= 1 && major <= 3,
          "npy: '" + path + "' has unsupported format version " + std::to_string(major));
  std::uint32_t header_len = 0;
  if (major == 1) {
    unsigned char b[2];
    in.read(reinterpret_cast<char*>(b), 2);
    header_len = b[0] | (b[1] << 8);
  } else {
    unsigned char b[4];
    in.read(reinterpret_cast<char*>(b), 4);
    header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
  }
  const std::uint64_t data_offset = (major == 1 ? 10u : 12u) + std::uint64_t{header_len};
  Require(static_cast<bool>(in) && header_len < (1u << 20) && data_offset <= file_size,
          "npy: '" + path + "' has a truncated or oversized header");
  std::string text(header_len, '\0');
  in.read(text.data(), header_len);
  Require(in.gcount() == static_cast<std::streamsize>(header_len),
          "npy: '" + path + "' has a truncated header");
  const NpyHeader h = HeaderParser(text, path).Parse();
  Require(h.descr == "<f4" || h.descr == "<f8",
          "npy: '" + path + "' has dtype '" + h.descr +
              "'; expected little-endian float32 '<f4' or float64 '<f8'");
  Require(!h.fortran_order, "npy: '" + path + "' is in Fortran order; expected C order");
  Require(h.shape.size() == 2, "npy: '" + path + "' is " + std::to_string(h.shape.size()) +
                                   "-D; expected a 2-D array (segments, dim)");
  const long long rows = h.shape[0], cols = h.shape[1];
  const std::uint64_t item = h.descr == "<f4" ? 4 : 8;
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
  // Dimensions are < 2^41 each (the parser's bound); the products are checked.
  std::uint64_t n = 0, bytes = 0;
  Require(!__builtin_mul_overflow(static_cast<std::uint64_t>(rows), static_cast<std::uint64_t>(cols), &n) &&
              !__builtin_mul_overflow(n, item, &bytes),
          "npy: '" + path + "' claims a shape of " + shape + " values, too large to address");
  Require(bytes <= file_size - data_offset,
          "npy: '" + path + "' is truncated: its header claims " + shape + " " + h.descr +
              " values (" + std::to_string(bytes) + " bytes) but the file holds " +
              std::to_string(file_size - data_offset) + " bytes of data");
  Require(n <= static_cast<std::uint64_t>(limits.max_npy_values),
          "npy: '" + path + "' holds " + shape + " = " + std::to_string(n) +
              " values, more than the limit of " + std::to_string(limits.max_npy_values) +
              " (InputLimits.max_npy_values)");
  std::vector<char> data(bytes);
  in.read(data.data(), static_cast<std::streamsize>(data.size()));
  Require(in.gcount() == static_cast<std::streamsize>(data.size()),
          "npy: '" + path + "' is truncated: expected " + shape + " values");
  Matrix m(rows, cols);
  if (item == 4) {
    // An empty array (0 rows or columns) has no storage: nothing to copy.
    if (!data.empty()) std::memcpy(m.data(), data.data(), data.size());
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      double v;
      std::memcpy(&v, data.data() + i * 8, 8);
      m.data()[i] = static_cast<float>(v);
    }
  }
  return m;
}

void WriteNpy(const std::string& path, const Matrix& m) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(m.rows()) + ", " + std::to_string(m.cols()) + "), }";
  // Pad so that magic + version + length + header is a multiple of 64 bytes.
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  Require(static_cast<bool>(out), "npy: cannot write '" + path + "'");
  out.write(kMagic, 6);
  const char version[2] = {1, 0};
  out.write(version, 2);
  const unsigned char len[2] = {static_cast<unsigned char>(header.size() & 0xff),
                                static_cast<unsigned char>(header.size() >> 8)};
  out.write(reinterpret_cast<const char*>(len), 2);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(reinterpret_cast<const char*>(m.data()),
            static_cast<std::streamsize>(m.size() * sizeof(float)));
  Require(static_cast<bool>(out), "npy: failed writing '" + path + "'");
}

namespace internal {
namespace {

class NpyDescriber : public Describer {
 public:
  explicit NpyDescriber(std::string dir) : dir_(std::move(dir)) {}

  Matrix Describe(const cv::Mat& image, const std::vector<Segment>& segments,
                  const std::string& image_path) override {
    const std::string stem = std::filesystem::path(image_path).stem().string();
    Require(!stem.empty(), "npy: image path '" + image_path + "' has no file name");
    const std::string path = (std::filesystem::path(dir_) / (stem + ".npy")).string();
    Matrix m = ReadNpy(path);
    Require(m.rows() == static_cast<Eigen::Index>(segments.size()),
            "npy: '" + path + "' has " + std::to_string(m.rows()) + " rows but image '" +
                image_path + "' has " + std::to_string(segments.size()) + " segments");
    Require(m.cols() > 0, "npy: '" + path + "' has descriptors of dimension 0");
    Require(dim_ == 0 || m.cols() == dim_,
            "npy: '" + path + "' has dimension " + std::to_string(m.cols()) +
                " but earlier files had " + std::to_string(dim_));
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      // Any finite row that is not all zero normalizes (NormalizeRows scales
      // by the largest magnitude first: 3e38 and 1e-45 are fine).
      Require(m.row(i).allFinite(), "npy: '" + path + "' row " + std::to_string(i) +
                                        " holds NaN or infinity; it cannot be l2-normalized");
      Require((m.row(i).array() != 0.f).any(),
              "npy: '" + path + "' row " + std::to_string(i) + " is zero; it cannot be l2-normalized");
    }
    NormalizeRows(m);
    dim_ = static_cast<int>(m.cols());
    return m;
  }

  int Dim() const override { return dim_; }
  std::string Name() const override { return "npy"; }

 private:
  std::string dir_;
  int dim_ = 0;
};

}  // namespace

std::unique_ptr<Describer> MakeNpyDescriber(const DescriberOptions& options) {
  return std::make_unique<NpyDescriber>(options.descriptors_dir);
}

}  // namespace internal
}  // namespace robohop
