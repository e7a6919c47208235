// Image files without OpenCV's imgcodecs: JPEG (libjpeg-turbo), PNG
// (libpng), WebP (libwebp) and TIFF (libtiff) decoded here; other formats
// through the OpenCV I/O plugin.
#include "robohop/core/image_io.h"

#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include <jpeglib.h>
#include <png.h>
#include <tiffio.h>
#include <webp/decode.h>

#include <opencv2/imgproc.hpp>

#include "robohop/core/atomic_file.h"
#include "robohop/core/error.h"
#include "robohop/core/file_type.h"
#include "robohop/core/opencv_io_plugin.h"

namespace robohop {
namespace fs = std::filesystem;

bool HasImageExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  for (const char* e : {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp", ".ppm", ".pgm"})
    if (ext == e) return true;
  return false;
}

void RequireRegularFile(const std::string& path, const std::string& what) {
  std::error_code ec;
  const fs::file_type type = fs::status(path, ec).type();
  if (type == fs::file_type::regular) return;
  if (type == fs::file_type::not_found) throw Error(what + ": no such file");
  if (const char* name = FileTypeName(type)) throw Error(what + ": is " + name + ", not a file");
  throw Error(what + ": " + (ec ? "cannot be read: " + ec.message() : std::string("is not a regular file")));
}

std::vector<std::string> ListImages(const std::vector<std::string>& inputs) {
  Require(!inputs.empty(), "no input images given");
  std::vector<std::string> out;
  for (const std::string& input : inputs) {
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      std::vector<std::string> files;
      for (const auto& entry : fs::directory_iterator(input, ec))
        if (entry.is_regular_file() && HasImageExtension(entry.path().string()))
          files.push_back(entry.path().string());
      Require(!ec, input + ": cannot list directory: " + ec.message());
      Require(!files.empty(), input + ": directory contains no image files");
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else {
      Require(fs::exists(input, ec), input + ": no such file or directory");
      out.push_back(input);
    }
  }
  return out;
}

namespace {

enum class Format { kJpeg, kPng, kWebp, kTiff, kOther };

Format Sniff(const std::vector<std::uint8_t>& b) {
  auto starts = [&](std::initializer_list<int> magic, std::size_t at = 0) {
    if (b.size() < at + magic.size()) return false;
    std::size_t i = at;
    for (int m : magic)
      if (b[i++] != m) return false;
    return true;
  };
  if (starts({0xFF, 0xD8, 0xFF})) return Format::kJpeg;
  if (starts({0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'})) return Format::kPng;
  if (starts({'R', 'I', 'F', 'F'}) && starts({'W', 'E', 'B', 'P'}, 8)) return Format::kWebp;
  if (starts({'I', 'I', 42, 0}) || starts({'M', 'M', 0, 42})) return Format::kTiff;
  return Format::kOther;
}

std::vector<std::uint8_t> ReadBytes(const std::string& path) {
  std::error_code ec;
  Require(fs::is_regular_file(path, ec), path + ": not a readable file");
  const std::uintmax_t size = fs::file_size(path, ec);
  Require(!ec, path + ": cannot read: " + ec.message());
  Require(size > 0, path + ": empty file, not an image");
  Require(size <= (std::uintmax_t{1} << 32), path + ": larger than 4 GiB, not read as an image");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  Require(in.good() || in.eof(), path + ": cannot read");
  Require(static_cast<std::uintmax_t>(in.gcount()) == size, path + ": changed while being read");
  return bytes;
}

void CheckSize(const std::string& path, std::uint64_t width, std::uint64_t height,
               std::uint64_t max_pixels = kMaxImagePixels) {
  Require(width > 0 && height > 0, path + ": the image has no pixels");
  Require(width <= (1u << 20) && height <= (1u << 20) && width * height <= max_pixels,
          path + ": " + std::to_string(width) + " x " + std::to_string(height) +
              " pixels is larger than robohop reads (at most " + std::to_string(max_pixels) + " pixels)");
}

// --- JPEG (libjpeg-turbo) ---------------------------------------------------

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {0};
};

void JpegFail(j_common_ptr cinfo) {
  auto* err = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, err->message);
  std::longjmp(err->jump, 1);
}

// Corrupt data (libjpeg's warnings, "Premature end of JPEG file" among
// them) is an error here: a truncated file must not map silently.
void JpegWarn(j_common_ptr cinfo, int level) {
  if (level < 0) JpegFail(cinfo);
}

cv::Mat DecodeJpeg(const std::vector<std::uint8_t>& bytes, const std::string& path,
                   std::uint64_t max_pixels = kMaxImagePixels) {
  jpeg_decompress_struct cinfo{};
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = &JpegFail;
  err.mgr.emit_message = &JpegWarn;
  // Objects changed after setjmp live on the heap: their owners are not.
  const auto out_ptr = std::make_unique<cv::Mat>();
  cv::Mat& out = *out_ptr;
  if (setjmp(err.jump) != 0) {
    jpeg_destroy_decompress(&cinfo);
    throw Error(path + ": corrupt or truncated JPEG: " + err.message);
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  const bool cmyk = cinfo.jpeg_color_space == JCS_CMYK || cinfo.jpeg_color_space == JCS_YCCK;
  cinfo.out_color_space = cmyk ? JCS_CMYK : JCS_EXT_BGR;
  if (static_cast<std::uint64_t>(cinfo.image_width) * cinfo.image_height > max_pixels ||
      cinfo.image_width == 0 || cinfo.image_height == 0) {
    const auto w = cinfo.image_width, h = cinfo.image_height;
    jpeg_destroy_decompress(&cinfo);
    CheckSize(path, w, h, max_pixels);
  }
  jpeg_start_decompress(&cinfo);
  out.create(static_cast<int>(cinfo.output_height), static_cast<int>(cinfo.output_width), cmyk ? CV_8UC4 : CV_8UC3);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = out.ptr<std::uint8_t>(static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  if (cmyk) {  // Adobe's inverted CMYK, as libjpeg delivers it
    cv::Mat bgr(out.size(), CV_8UC3);
    for (int r = 0; r < out.rows; ++r) {
      const std::uint8_t* s = out.ptr<std::uint8_t>(r);
      std::uint8_t* d = bgr.ptr<std::uint8_t>(r);
      for (int c = 0; c < out.cols; ++c, s += 4, d += 3) {
        d[0] = static_cast<std::uint8_t>(s[2] * s[3] / 255);
        d[1] = static_cast<std::uint8_t>(s[1] * s[3] / 255);
        d[2] = static_cast<std::uint8_t>(s[0] * s[3] / 255);
      }
    }
    return bgr;
  }
  return out;
}

// --- PNG (libpng) -----------------------------------------------------------

struct PngReadState {
  const std::vector<std::uint8_t>* bytes;
  std::size_t offset = 8;  // after the signature
  std::string error;
};

void PngError(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngReadState*>(png_get_error_ptr(png));
  if (state) state->error = message;
  png_longjmp(png, 1);
}

void PngWarning(png_structp, png_const_charp) {}

void PngReadBytes(png_structp png, png_bytep out, png_size_t n) {
  auto* state = static_cast<PngReadState*>(png_get_io_ptr(png));
  if (state->offset + n > state->bytes->size()) png_error(png, "the file is truncated");
  std::memcpy(out, state->bytes->data() + state->offset, n);
  state->offset += n;
}

// Decodes to BGR 8-bit (`unchanged` false) or as stored (grey/BGR/BGRA, 8
// or 16 bits).
cv::Mat DecodePng(const std::vector<std::uint8_t>& bytes, const std::string& path, bool unchanged,
                  std::uint64_t max_pixels = kMaxImagePixels) {
  PngReadState state{&bytes, 8, {}};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, &PngError, &PngWarning);
  Require(png != nullptr, path + ": out of memory reading PNG");
  png_infop info = png_create_info_struct(png);
  // Objects changed after setjmp live on the heap: their owners are not.
  const auto out = std::make_unique<cv::Mat>();
  const auto rows = std::make_unique<std::vector<png_bytep>>();
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error(path + ": corrupt or truncated PNG: " + state.error);
  }
  png_set_read_fn(png, &state, &PngReadBytes);
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info), height = png_get_image_height(png, info);
  if (static_cast<std::uint64_t>(width) * height > max_pixels || width == 0 || height == 0) {
    png_destroy_read_struct(&png, &info, nullptr);
    CheckSize(path, width, height, max_pixels);
  }
  const int color = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  png_set_expand(png);  // palette -> RGB, grey < 8 bits -> 8, tRNS -> alpha
  if (depth == 16) {
    if (unchanged) png_set_swap(png);  // little-endian 16-bit samples
    else png_set_strip_16(png);        // the high byte, as cv::imread does
  }
  const bool has_alpha = (color & PNG_COLOR_MASK_ALPHA) || png_get_valid(png, info, PNG_INFO_tRNS);
  const bool grey = !(color & PNG_COLOR_MASK_COLOR);
  int channels = 3;
  if (unchanged) {
    if (grey && !has_alpha) channels = 1;
    else if (grey) png_set_gray_to_rgb(png), channels = 4;
    else channels = has_alpha ? 4 : 3;
  } else {
    if (grey) png_set_gray_to_rgb(png);
    if (has_alpha) png_set_strip_alpha(png);
  }
  if (channels >= 3) png_set_bgr(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int bytes_per_sample = (unchanged && depth == 16) ? 2 : 1;
  if (png_get_rowbytes(png, info) != static_cast<std::size_t>(width) * channels * bytes_per_sample) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error(path + ": unexpected PNG layout");
  }
  out->create(static_cast<int>(height), static_cast<int>(width),
              CV_MAKETYPE(bytes_per_sample == 2 ? CV_16U : CV_8U, channels));
  rows->resize(height);
  for (png_uint_32 r = 0; r < height; ++r) (*rows)[r] = out->ptr<png_byte>(static_cast<int>(r));
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return *out;
}

// --- WebP, TIFF, others -----------------------------------------------------

cv::Mat DecodeWebp(const std::vector<std::uint8_t>& bytes, const std::string& path,
                   std::uint64_t max_pixels = kMaxImagePixels) {
  int width = 0, height = 0;
  Require(WebPGetInfo(bytes.data(), bytes.size(), &width, &height) != 0, path + ": corrupt WebP");
  CheckSize(path, static_cast<std::uint64_t>(width), static_cast<std::uint64_t>(height), max_pixels);
  cv::Mat out(height, width, CV_8UC3);
  Require(WebPDecodeBGRInto(bytes.data(), bytes.size(), out.data, out.total() * out.elemSize(),
                            static_cast<int>(out.step)) != nullptr,
          path + ": corrupt or truncated WebP");
  return out;
}

void TiffSilent(const char*, const char*, va_list) {}

cv::Mat DecodeTiff(const std::string& path) {
  TIFFSetWarningHandler(&TiffSilent);
  TIFFSetErrorHandler(&TiffSilent);
  TIFF* tif = TIFFOpen(path.c_str(), "r");
  Require(tif != nullptr, path + ": corrupt TIFF");
  std::uint32_t width = 0, height = 0;
  TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &width);
  TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &height);
  if (static_cast<std::uint64_t>(width) * height > kMaxImagePixels || width == 0 || height == 0) {
    TIFFClose(tif);
    CheckSize(path, width, height);
  }
  cv::Mat rgba(static_cast<int>(height), static_cast<int>(width), CV_8UC4);
  const int ok = TIFFReadRGBAImageOriented(tif, width, height, rgba.ptr<std::uint32_t>(), ORIENTATION_TOPLEFT, 0);
  TIFFClose(tif);
  Require(ok != 0, path + ": corrupt or unsupported TIFF");
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);  // ABGR words are R, G, B, A bytes in memory
  return bgr;
}

cv::Mat DecodeOther(const std::vector<std::uint8_t>& bytes, const std::string& path, bool unchanged) {
  const internal::OpenCvIoApi& api = internal::OpenCvIo("reading " + path);
  std::string error;
  // cv::IMREAD_UNCHANGED = -1, cv::IMREAD_COLOR = 1.
  cv::Mat m = api.decode(bytes, unchanged ? -1 : 1, &error);
  Require(!m.empty(), path + ": cannot decode as an image (" + error + ")");
  CheckSize(path, static_cast<std::uint64_t>(m.cols), static_cast<std::uint64_t>(m.rows));
  return m;
}

cv::Mat Read(const std::string& path, bool unchanged) {
  const std::vector<std::uint8_t> bytes = ReadBytes(path);
  switch (Sniff(bytes)) {
    case Format::kJpeg: return DecodeJpeg(bytes, path);
    case Format::kPng: return DecodePng(bytes, path, unchanged);
    case Format::kWebp: return DecodeWebp(bytes, path);
    case Format::kTiff: return DecodeTiff(path);
    case Format::kOther: break;
  }
  return DecodeOther(bytes, path, unchanged);
}

// --- Writing ----------------------------------------------------------------

void PngWriteBytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

void PngFlush(png_structp) {}

std::vector<std::uint8_t> EncodeJpeg(const cv::Mat& image, const std::string& path) {
  Require(image.type() == CV_8UC3 || image.type() == CV_8UC1,
          path + ": JPEG takes 8-bit grey or BGR images");
  jpeg_compress_struct cinfo{};
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = &JpegFail;
  struct Dest {
    unsigned char* buffer = nullptr;
    unsigned long size = 0;
    ~Dest() { std::free(buffer); }
  };
  const auto dest = std::make_unique<Dest>();  // changed after setjmp: on the heap
  if (setjmp(err.jump) != 0) {
    jpeg_destroy_compress(&cinfo);
    throw Error(path + ": cannot encode JPEG: " + err.message);
  }
  jpeg_create_compress(&cinfo);
  jpeg_mem_dest(&cinfo, &dest->buffer, &dest->size);
  cinfo.image_width = static_cast<JDIMENSION>(image.cols);
  cinfo.image_height = static_cast<JDIMENSION>(image.rows);
  cinfo.input_components = image.channels();
  cinfo.in_color_space = image.channels() == 3 ? JCS_EXT_BGR : JCS_GRAYSCALE;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, 95, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(image.ptr<std::uint8_t>(static_cast<int>(cinfo.next_scanline)));
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  return std::vector<std::uint8_t>(dest->buffer, dest->buffer + dest->size);
}

}  // namespace

cv::Mat ReadImage(const std::string& path) {
  cv::Mat m = Read(path, false);  // every decoder gives BGR 8-bit here (imdecode with IMREAD_COLOR too)
  Require(m.type() == CV_8UC3, path + ": cannot decode as an 8-bit colour image");
  return m;
}

cv::Mat ReadImageUnchanged(const std::string& path) { return Read(path, true); }

cv::Mat RawImageToBgr(const std::string& encoding, std::uint32_t width, std::uint32_t height, std::size_t step,
                      const std::uint8_t* data, std::size_t size, const std::string& what) {
  CheckSize(what, width, height);
  struct Kind {
    int type, code;  // OpenCV type of the data, cvtColor code to BGR (-1: none)
  };
  static const std::map<std::string, Kind> kinds = {
      {"bgr8", {CV_8UC3, -1}},
      {"8UC3", {CV_8UC3, -1}},
      {"rgb8", {CV_8UC3, cv::COLOR_RGB2BGR}},
      {"bgra8", {CV_8UC4, cv::COLOR_BGRA2BGR}},
      {"rgba8", {CV_8UC4, cv::COLOR_RGBA2BGR}},
      {"mono8", {CV_8UC1, cv::COLOR_GRAY2BGR}},
      {"8UC1", {CV_8UC1, cv::COLOR_GRAY2BGR}},
      {"mono16", {CV_16UC1, cv::COLOR_GRAY2BGR}},
      {"16UC1", {CV_16UC1, cv::COLOR_GRAY2BGR}}};
  const auto it = kinds.find(encoding);
  Require(it != kinds.end(), what + ": image encoding '" + encoding +
                                 "' is not supported (bgr8, rgb8, bgra8, rgba8, mono8, mono16)");
  const std::size_t row = std::size_t{width} * CV_ELEM_SIZE(it->second.type);
  Require(step >= row, what + ": step " + std::to_string(step) + " is less than a row of " + std::to_string(row) +
                           " bytes (" + std::to_string(width) + " x " + std::to_string(height) + " " + encoding + ")");
  Require(data != nullptr && size >= step * (std::size_t{height} - 1) + row,
          what + ": " + std::to_string(size) + " bytes of data, " + std::to_string(width) + " x " +
              std::to_string(height) + " " + encoding + " with step " + std::to_string(step) + " needs " +
              std::to_string(step * std::size_t{height}));
  const cv::Mat view(static_cast<int>(height), static_cast<int>(width), it->second.type,
                     const_cast<std::uint8_t*>(data), step);
  cv::Mat eight = view;
  if (view.depth() == CV_16U) view.convertTo(eight, CV_8U, 1.0 / 256);
  cv::Mat bgr;
  if (it->second.code < 0) bgr = eight.clone();
  else cv::cvtColor(eight, bgr, it->second.code);
  return bgr;
}

cv::Mat DecodeImage(const std::vector<std::uint8_t>& bytes, const std::string& what, std::uint64_t max_pixels) {
  Require(!bytes.empty(), what + ": empty, not an image");
  Require(max_pixels <= kMaxImagePixels, what + ": max_pixels is above kMaxImagePixels");
  cv::Mat m;
  switch (Sniff(bytes)) {
    case Format::kJpeg: m = DecodeJpeg(bytes, what, max_pixels); break;
    case Format::kPng: m = DecodePng(bytes, what, false, max_pixels); break;
    case Format::kWebp: m = DecodeWebp(bytes, what, max_pixels); break;
    // Other formats would go through OpenCV, which allocates before robohop
    // could check the size: refused for data from the network.
    default: throw Error(what + ": not a JPEG, PNG or WebP image");
  }
  Require(m.type() == CV_8UC3, what + ": cannot decode as an 8-bit colour image");
  return m;
}

std::vector<std::uint8_t> EncodePng(const cv::Mat& image) {
  Require(!image.empty(), "cannot encode an empty image as PNG");
  const int type = image.type();
  Require(type == CV_8UC1 || type == CV_8UC3 || type == CV_8UC4 || type == CV_16UC1,
          "PNG takes 8-bit grey, BGR or BGRA, or 16-bit grey images");
  const auto out = std::make_unique<std::vector<std::uint8_t>>();  // changed after setjmp: on the heap
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  Require(png != nullptr, "out of memory encoding PNG");
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error("cannot encode PNG");
  }
  png_set_write_fn(png, out.get(), &PngWriteBytes, &PngFlush);
  const int channels = image.channels();
  const int color = channels == 1 ? PNG_COLOR_TYPE_GRAY : channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols), static_cast<png_uint_32>(image.rows),
               image.depth() == CV_16U ? 16 : 8, color, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);
  png_write_info(png, info);
  if (channels >= 3) png_set_bgr(png);
  if (image.depth() == CV_16U) png_set_swap(png);
  for (int r = 0; r < image.rows; ++r) png_write_row(png, const_cast<png_bytep>(image.ptr<png_byte>(r)));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return std::move(*out);
}

void WriteImage(const std::string& path, const cv::Mat& image, const std::string& what) {
  Require(!path.empty(), what + ": an output file name is required");
  Require(!image.empty(), what + ": nothing to write to " + path + " (empty image)");
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  Require(parent.empty() || fs::is_directory(parent, ec),
          what + ": cannot write " + path + ": directory " + parent.string() + " does not exist");
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  std::vector<std::uint8_t> bytes;
  if (ext == ".jpg" || ext == ".jpeg") {
    bytes = EncodeJpeg(image, path);
  } else {
    try {
      bytes = EncodePng(image);
    } catch (const Error& e) {
      throw Error(what + ": cannot write " + path + ": " + e.what());
    }
  }
  try {
    AtomicFile file(path);
    file.Write(bytes.data(), bytes.size());
    file.Commit();
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
}

}  // namespace robohop
