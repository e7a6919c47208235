#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/description/describer.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

// Writes a .npy file with the given header dict and payload (version 1 or 2).
void WriteRaw(const std::string& path, const std::string& dict, const std::string& payload,
              int version = 1) {
  std::string header = dict;
  const std::size_t pre = version == 1 ? 10 : 12;
  header.append((64 - (pre + header.size() + 1) % 64) % 64, ' ');
  header.push_back('\n');
  std::ofstream out(path, std::ios::binary);
  out.write("\x93NUMPY", 6);
  out.put(static_cast<char>(version));
  out.put(0);
  const std::size_t n = header.size();
  out.put(static_cast<char>(n & 0xff));
  out.put(static_cast<char>((n >> 8) & 0xff));
  if (version != 1) {
    out.put(0);
    out.put(0);
  }
  out << header << payload;
}

template <typename T>
std::string Bytes(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

std::string ReadError(const std::string& path) {
  try {
    ReadNpy(path);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected robohop::Error reading " << path;
  return "";
}

TEST(Npy, RoundTrip) {
  testing::TempDir dir;
  Matrix m(3, 5);
  for (int i = 0; i < 15; ++i) m.data()[i] = 0.25f * i - 1.f;
  WriteNpy(dir.File("m.npy"), m);
  EXPECT_EQ(ReadNpy(dir.File("m.npy")), m);
  // The header block is padded to 64 bytes, as NumPy does.
  std::ifstream in(dir.File("m.npy"), std::ios::binary | std::ios::ate);
  EXPECT_EQ((static_cast<long>(in.tellg()) - 15 * 4) % 64, 0);
  WriteNpy(dir.File("empty.npy"), Matrix(0, 7));
  const Matrix e = ReadNpy(dir.File("empty.npy"));
  EXPECT_EQ(e.rows(), 0);
  EXPECT_EQ(e.cols(), 7);
}

TEST(Npy, ReadsFloat64AndVersion2AndDoubleQuotes) {
  testing::TempDir dir;
  WriteRaw(dir.File("d.npy"), "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }",
           Bytes(std::vector<double>{1.5, -2, 3, 4}));
  const Matrix d = ReadNpy(dir.File("d.npy"));
  ASSERT_EQ(d.rows(), 2);
  EXPECT_FLOAT_EQ(d(0, 0), 1.5f);
  EXPECT_FLOAT_EQ(d(0, 1), -2.f);
  EXPECT_FLOAT_EQ(d(1, 0), 3.f);
  WriteRaw(dir.File("v2.npy"), "{\"shape\": (1,3), \"fortran_order\": False, \"descr\": \"<f4\"}",
           Bytes(std::vector<float>{7, 8, 9}), 2);
  const Matrix v2 = ReadNpy(dir.File("v2.npy"));
  ASSERT_EQ(v2.cols(), 3);
  EXPECT_EQ(v2(0, 2), 9.f);
}

TEST(Npy, ErrorsNameTheFileAndTheProblem) {
  testing::TempDir dir;
  const std::string four = Bytes(std::vector<float>{1, 2, 3, 4});
  struct Case {
    std::string name, dict, expect;
  };
  const std::vector<Case> cases = {
      {"int.npy", "{'descr': '<i4', 'fortran_order': False, 'shape': (2, 2), }", "dtype"},
      {"big.npy", "{'descr': '>f4', 'fortran_order': False, 'shape': (2, 2), }", "dtype"},
      {"fortran.npy", "{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }", "Fortran"},
      {"1d.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (4,), }", "1-D"},
      {"3d.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 2, 2), }", "3-D"},
      {"short.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }", "truncated"},
      {"garbled.npy", "{'descr': '<f4', 'fortran_order': Maybe, 'shape': (2, 2), }", "header"},
      {"nokey.npy", "{'descr': '<f4', 'shape': (2, 2), }", "fortran_order"},
  };
  for (const Case& c : cases) {
    WriteRaw(dir.File(c.name), c.dict, four);
    const std::string msg = ReadError(dir.File(c.name));
    EXPECT_NE(msg.find(c.name), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
  }
  std::ofstream(dir.File("text.npy")) << "hello, not numpy";
  EXPECT_NE(ReadError(dir.File("text.npy")).find("not a .npy"), std::string::npos);
  const std::string missing = ReadError(dir.File("missing.npy"));
  EXPECT_NE(missing.find("missing.npy"), std::string::npos);
  EXPECT_NE(missing.find("does not exist"), std::string::npos);
}

Segment Dummy() {
  cv::Mat m(4, 4, CV_8UC1, cv::Scalar(0));
  m.at<std::uint8_t>(1, 1) = 255;
  return MakeSegment(EncodeMask(m));
}

TEST(NpyDescriber, ReadsByStemNormalizesRowsAndChecksCounts) {
  testing::TempDir dir;
  Matrix m(2, 3);
  m << 3, 0, 4, 0, -2, 0;
  WriteNpy(dir.File("Image007.npy"), m);
  DescriberOptions o;
  o.method = DescriberMethod::kNpy;
  o.descriptors_dir = dir.path().string();
  const auto d = CreateDescriber(o);
  const cv::Mat img(4, 4, CV_8UC3, cv::Scalar(0));
  const Matrix h = d->Describe(img, {Dummy(), Dummy()}, "/images/Image007.jpg");
  EXPECT_EQ(d->Dim(), 3);
  EXPECT_FLOAT_EQ(h(0, 0), 0.6f);
  EXPECT_FLOAT_EQ(h(0, 2), 0.8f);
  EXPECT_FLOAT_EQ(h(1, 1), -1.f);
  try {
    d->Describe(img, {Dummy(), Dummy(), Dummy()}, "/images/Image007.jpg");
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("Image007.npy"), std::string::npos) << msg;
    EXPECT_NE(msg.find("2 rows"), std::string::npos) << msg;
    EXPECT_NE(msg.find("3 segments"), std::string::npos) << msg;
  }
  try {
    d->Describe(img, {Dummy()}, "/images/Image008.jpg");
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Image008.npy"), std::string::npos) << e.what();
  }
  WriteNpy(dir.File("wide.npy"), Matrix::Ones(1, 5));
  EXPECT_THROW(d->Describe(img, {Dummy()}, "wide.png"), Error);  // dim changed 3 -> 5
  WriteNpy(dir.File("zero.npy"), Matrix::Zero(1, 3));
  EXPECT_THROW(d->Describe(img, {Dummy()}, "zero.png"), Error);
}

// Issue 24 item 15: rows of 3e38 (whose squares overflow) or 1e-45 (whose
// squares underflow) became zero vectors; they normalize like any other.
TEST(NpyDescriber, HugeAndTinyRowsNormalizeToUnitRows) {
  testing::TempDir dir;
  Matrix m(3, 4);
  m << 3e38f, -3e38f, 3e38f, 3e38f, 1e-45f, 0, -1e-45f, 1e-45f, 2e-40f, 0, 0, 0;
  WriteNpy(dir.File("extreme.npy"), m);
  DescriberOptions o;
  o.method = DescriberMethod::kNpy;
  o.descriptors_dir = dir.path().string();
  const auto d = CreateDescriber(o);
  const cv::Mat img(4, 4, CV_8UC3, cv::Scalar(0));
  const Matrix h = d->Describe(img, {Dummy(), Dummy(), Dummy()}, "extreme.png");
  for (Eigen::Index i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_NEAR(h.row(i).norm(), 1.f, 1e-6f);
  }
  EXPECT_NEAR(h(0, 1), -0.5f, 1e-6f);
  EXPECT_NEAR(h(1, 2), -1.f / std::sqrt(3.f), 1e-6f);
  EXPECT_FLOAT_EQ(h(2, 0), 1.f);
  // The one home of the normalization, used by every describer and Python.
  Matrix direct = m;
  NormalizeRows(direct);
  EXPECT_TRUE(direct.isApprox(h));
  Matrix bad(2, 2);
  bad << 0, 0, std::numeric_limits<float>::infinity(), 1;
  NormalizeRows(bad);
  EXPECT_TRUE(bad.isZero());
  // A zero row and a non-finite one are refused, naming the file and row.
  WriteNpy(dir.File("zerorow.npy"), Matrix::Zero(1, 4));
  try {
    d->Describe(img, {Dummy()}, "zerorow.png");
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("zerorow.npy' row 0 is zero"), std::string::npos) << e.what();
  }
}

// Issue 13, case 4: a tiny file whose header claims a huge shape is refused
// from the file's length, before anything is allocated, naming the file.
TEST(Npy, HugeShapeInATinyFileIsRefusedBeforeAllocating) {
  testing::TempDir dir;
  const std::string payload(100, '\0');
  for (const char* shape : {"(1000000, 490)", "(1000000, 4294)"}) {
    const std::string path = dir.File("bomb.npy");
    WriteRaw(path, std::string("{'descr': '<f8', 'fortran_order': False, 'shape': ") + shape + ", }",
             payload);
    ASSERT_LT(std::filesystem::file_size(path), 300u);
    const std::string msg = ReadError(path);
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("is truncated: its header claims"), std::string::npos) << msg;
  }
}

TEST(Npy, ShapeProductThatWrapsAroundIsRefused) {
  testing::TempDir dir;
  const std::string path = dir.File("wrap.npy");
  // 2^32 x 2^32 = 2^64: wrapped to 0 in 64 bits, it passed the size check.
  WriteRaw(path, "{'descr': '<f4', 'fortran_order': False, 'shape': (4294967296, 4294967296), }", "");
  const std::string msg = ReadError(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("too large to address"), std::string::npos) << msg;
}

TEST(Npy, ArraysBeyondTheValueLimitAreRefusedAndTheLimitCanBeRaised) {
  testing::TempDir dir;
  const std::string path = dir.File("m.npy");
  WriteNpy(path, Matrix::Ones(4, 4));
  InputLimits limits;
  EXPECT_TRUE(limits.IsValid(nullptr));
  limits.max_npy_values = 15;
  try {
    ReadNpy(path, limits);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("InputLimits.max_npy_values"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  limits.max_npy_values = 16;
  EXPECT_EQ(ReadNpy(path, limits).rows(), 4);
}

}  // namespace
}  // namespace robohop
