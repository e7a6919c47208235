#include "robohop/export/zip_writer.h"

#include <zip.h>
#include <zlib.h>

#include <bit>

#include "robohop/core/error.h"

namespace robohop::internal {
namespace {

static_assert(std::endian::native == std::endian::little, "npy output assumes little endian");

constexpr zip_uint16_t kDosDate = (0 << 9) | (1 << 5) | 1;  // 1980-01-01, reproducible output

std::string Quoted(const std::string& path) { return "'" + path + "'"; }

// A source that reads `inner` but does not tell its size: libzip then
// writes a ZIP64 local header (the entry might exceed 4 GiB).
zip_int64_t SizeHidingSource(void* user, void* data, zip_uint64_t len, zip_source_cmd_t cmd) {
  auto* inner = static_cast<zip_source_t*>(user);
  switch (cmd) {
    case ZIP_SOURCE_OPEN: return zip_source_open(inner);
    case ZIP_SOURCE_READ: return zip_source_read(inner, data, len);
    case ZIP_SOURCE_CLOSE: return zip_source_close(inner);
    case ZIP_SOURCE_STAT: zip_stat_init(static_cast<zip_stat_t*>(data)); return sizeof(zip_stat_t);
    case ZIP_SOURCE_ERROR: return zip_error_to_data(zip_source_error(inner), data, len);
    case ZIP_SOURCE_FREE: zip_source_free(inner); return 0;
    case ZIP_SOURCE_SUPPORTS:
      return zip_source_make_command_bitmap(ZIP_SOURCE_OPEN, ZIP_SOURCE_READ, ZIP_SOURCE_CLOSE, ZIP_SOURCE_STAT,
                                            ZIP_SOURCE_ERROR, ZIP_SOURCE_FREE, -1);
    default: return -1;
  }
}

}  // namespace

std::uint32_t Crc32(const void* data, std::size_t n, std::uint32_t crc) {
  return static_cast<std::uint32_t>(crc32_z(crc, static_cast<const Bytef*>(data), n));
}

struct ZipWriter::Impl {
  AtomicFile* out;
  bool force_zip64;
  zip_t* archive = nullptr;
  ~Impl() {
    if (archive != nullptr) zip_discard(archive);
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw Error("cannot write " + Quoted(out->path()) + ": " + what);
  }
};

ZipWriter::ZipWriter(AtomicFile* out, bool force_zip64) : impl_(new Impl{out, force_zip64}) {
  int code = 0;
  impl_->archive = zip_open(out->partial_path().c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  if (impl_->archive == nullptr) {
    zip_error_t error;
    zip_error_init_with_code(&error, code);
    const std::string message = zip_error_strerror(&error);
    zip_error_fini(&error);
    impl_->Fail(message);
  }
}

ZipWriter::~ZipWriter() = default;

void ZipWriter::Add(const std::string& name, const std::vector<Piece>& pieces) {
  zip_t* za = impl_->archive;
  Require(za != nullptr, Quoted(impl_->out->path()) + ": zip entry added after Finish()");
  std::vector<zip_buffer_fragment_t> fragments;
  for (const Piece& p : pieces)
    if (p.size > 0) fragments.push_back({static_cast<zip_uint8_t*>(const_cast<void*>(p.data)), p.size});
  zip_source_t* source = zip_source_buffer_fragment(za, fragments.data(), fragments.size(), 0);
  if (source != nullptr && impl_->force_zip64) {
    zip_source_t* hiding = zip_source_function(za, SizeHidingSource, source);
    if (hiding == nullptr) zip_source_free(source);
    source = hiding;
  }
  if (source == nullptr) impl_->Fail(zip_strerror(za));
  const zip_int64_t index = zip_file_add(za, name.c_str(), source, ZIP_FL_ENC_UTF_8);
  if (index < 0) {
    zip_source_free(source);
    impl_->Fail("entry " + Quoted(name) + ": " + zip_strerror(za));
  }
  const auto i = static_cast<zip_uint64_t>(index);
  if (zip_set_file_compression(za, i, ZIP_CM_STORE, 0) != 0 || zip_file_set_dostime(za, i, 0, kDosDate, 0) != 0 ||
      zip_file_set_external_attributes(za, i, 0, ZIP_OPSYS_UNIX, 0100644u << 16) != 0)  // rw-r--r--
    impl_->Fail("entry " + Quoted(name) + ": " + zip_strerror(za));
}

void ZipWriter::Finish() {
  zip_t* za = impl_->archive;
  Require(za != nullptr, Quoted(impl_->out->path()) + ": zip archive finished twice");
  // libzip writes a file of its own beside the partial one and renames it
  // there; on failure it removes it, and zip_discard (~Impl) frees `za`.
  if (zip_close(za) != 0) impl_->Fail(zip_strerror(za));
  impl_->archive = nullptr;
  kept_.clear();
}

std::string NpyHeader(const std::string& descr, const std::vector<std::uint64_t>& shape) {
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    dict += std::to_string(shape[i]);
    if (i + 1 < shape.size() || shape.size() == 1) dict += ",";
    if (i + 1 < shape.size()) dict += " ";
  }
  dict += "), }";
  // magic (6) + version (2) + header length (2) + dict + padding + '\n'.
  const std::size_t unpadded = 10 + dict.size() + 1;
  const std::size_t total = (unpadded + 63) / 64 * 64;
  Require(total - 10 <= 0xFFFF, "npy header too long");
  std::string out("\x93NUMPY\x01\x00", 8);
  out.push_back(static_cast<char>((total - 10) & 0xFF));
  out.push_back(static_cast<char>((total - 10) >> 8));
  out += dict;
  out.append(total - unpadded, ' ');
  out += '\n';
  return out;
}

}  // namespace robohop::internal
