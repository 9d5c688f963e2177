#include "store/framed_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/error.hpp"

// Reading is two passes over the bytes: this file frames every section and verifies
// every checksum before any payload is decoded (the caller's pass), so a decoder never
// sees bytes that are not what the writer wrote, and no count read from a corrupt
// file sizes an allocation.

namespace tnm::store_detail {
namespace {

constexpr char kTrailer[8] = {'T', 'N', 'M', 'E', 'N', 'D', '\0', '\0'};
constexpr std::size_t kSectionOverhead = 4 + 8 + 4;  // tag, payload length, crc32

std::string printable_tag(std::string_view tag) {
  std::string s;
  for (unsigned char c : tag) {
    if (c >= 0x20 && c < 0x7F) {
      s += static_cast<char>(c);
    } else {
      char b[5];
      std::snprintf(b, sizeof b, "\\x%02X", c);
      s += b;
    }
  }
  return s;
}

// The magic and version at the start of `all` (at least the magic's size, or all of a
// shorter file); throws as read_sections does.
void check_magic_and_version(std::string_view all, const std::string& what, const FileKind& kind) {
  const std::string bad_magic = what + ": not a tnm " + kind.noun + " file (bad magic)";
  // Every proper prefix of a file (an empty file included) reports "truncated".
  if (all.size() < kind.magic.size()) {
    if (std::memcmp(all.data(), kind.magic.data(), all.size()) != 0) throw RuntimeError(bad_magic);
    throw RuntimeError(what + ": truncated at byte " + std::to_string(all.size()));
  }
  if (std::memcmp(all.data(), kind.magic.data(), kind.magic.size()) != 0) throw RuntimeError(bad_magic);
  if (all.size() < kind.magic.size() + 4)
    throw RuntimeError(what + ": truncated at byte " + std::to_string(all.size()));
  ByteReader r(all, 0, what);
  r.bytes(kind.magic.size());
  const std::uint32_t version = r.u32();
  if (version != kind.version)
    throw RuntimeError(what + ": format version " + std::to_string(version) + ", this tnm reads " +
                       std::to_string(kind.version));
}

}  // namespace

FramedWriter::FramedWriter(const FileKind& kind, std::size_t reserve) {
  w_.reserve(reserve);
  w_.bytes(kind.magic.data(), kind.magic.size());
  w_.u32(kind.version);
  w_.u32(static_cast<std::uint32_t>(kind.tags.size()));
}

FramedStream::FramedStream(const FileKind& kind, std::function<void(std::string_view)> out)
    : out_(std::move(out)), w_([this](std::string_view b) { take(b); }) {
  w_.bytes(kind.magic.data(), kind.magic.size());
  w_.u32(kind.version);
  w_.u32(static_cast<std::uint32_t>(kind.tags.size()));
}

// A payload's bytes are checksummed once: the file's CRC takes the section's by
// crc32_combine when the section ends.
void FramedStream::take(std::string_view bytes) {
  if (in_payload_)
    section_crc_ = crc32(bytes.data(), bytes.size(), section_crc_);
  else
    file_crc_ = crc32(bytes.data(), bytes.size(), file_crc_);
  out_(bytes);
}

void FramedStream::size_changed(const char* tag) {
  throw RuntimeError(std::string("framed file: section ") + printable_tag(std::string_view(tag, 4)) +
                     " is not the size it was measured at");
}

std::uint32_t FramedStream::finish() {
  w_.flush();
  const std::uint32_t before = file_crc_;
  w_.bytes(kTrailer, sizeof kTrailer);
  w_.u32(before);
  w_.flush();
  return file_crc_;
}

std::uint64_t FramedStream::file_size(const FileKind& kind, std::span<const std::uint64_t> payloads) {
  std::uint64_t n = kind.magic.size() + 4 + 4 + sizeof kTrailer + 4;
  for (const std::uint64_t p : payloads) n += kSectionOverhead + p;
  return n;
}

std::string FramedWriter::finish() {
  const std::uint32_t file_crc = crc32(w_.data(), w_.size());
  w_.bytes(kTrailer, sizeof kTrailer);
  w_.u32(file_crc);
  return w_.take();
}

std::vector<SectionView> read_sections(std::string_view all, const std::string& what, const FileKind& kind) {
  check_magic_and_version(all, what, kind);
  ByteReader top(all, 0, what);
  top.bytes(kind.magic.size());
  top.u32();  // the version
  const std::size_t count_at = top.offset();
  const std::uint32_t num_sections = top.u32();
  // A truncated file and a corrupt count look alike here; either way nothing is read.
  if (num_sections > top.remaining() / kSectionOverhead)
    top.fail("truncated at byte " + std::to_string(all.size()) + " (the header at byte " +
             std::to_string(count_at) + " declares " + std::to_string(num_sections) + " sections, " +
             std::to_string(top.remaining()) + " bytes remain)");

  std::vector<SectionView> sections(kind.tags.size());
  std::uint32_t file_crc = crc32(all.data(), top.offset());
  for (std::uint32_t i = 0; i < num_sections; ++i) {
    const std::size_t at = top.offset();
    const std::string_view tag = top.bytes(4);
    const std::uint64_t len = top.u64();
    if (len > top.remaining() || top.remaining() - len < 4)
      throw RuntimeError(what + ": truncated at byte " + std::to_string(all.size()) + " (section " +
                         printable_tag(tag) + " at byte " + std::to_string(at) + " declares " +
                         std::to_string(len) + " payload bytes, " + std::to_string(top.remaining()) +
                         " remain)");
    const std::size_t payload_at = top.offset();
    const std::string_view payload = top.bytes(len);
    const std::uint32_t stored = top.u32();
    const std::uint32_t payload_crc = crc32(payload.data(), payload.size());
    if (payload_crc != stored)
      throw RuntimeError(what + ": section " + printable_tag(tag) + " checksum mismatch (at byte " +
                         std::to_string(at) + ")");
    // The file's CRC so far, each byte read once: the framing, then the payload's CRC.
    file_crc = crc32(all.data() + at, payload_at - at, file_crc);
    file_crc = crc32_combine(file_crc, payload_crc, len);
    file_crc = crc32(all.data() + payload_at + len, 4, file_crc);
    std::size_t t = 0;
    while (t < kind.tags.size() && tag != kind.tags[t]) ++t;
    if (t == kind.tags.size()) continue;  // an optional section this version does not know: skipped
    if (sections[t].present)
      throw RuntimeError(what + ": section " + std::string(tag) + " appears twice (again at byte " +
                         std::to_string(at) + ")");
    sections[t] = {payload, payload_at, true};
  }
  const std::size_t trailer_at = top.offset();
  if (top.bytes(sizeof kTrailer) != std::string_view(kTrailer, sizeof kTrailer))
    throw RuntimeError(what + ": expected the trailer at byte " + std::to_string(trailer_at) +
                       " (section count or a section length is corrupt)");
  if (top.u32() != file_crc) throw RuntimeError(what + ": file checksum mismatch (trailer)");
  if (top.remaining())
    throw RuntimeError(what + ": " + std::to_string(top.remaining()) +
                       " bytes of trailing garbage after the trailer at byte " +
                       std::to_string(top.offset()));
  for (std::size_t t = 0; t < kind.tags.size(); ++t)
    if (!sections[t].present) throw RuntimeError(what + ": missing section " + kind.tags[t]);
  return sections;
}

std::string read_leading_section(const std::filesystem::path& path, const std::string& what,
                                 const FileKind& kind, std::uint64_t* file_size) {
  const auto fail = [&](int err) -> void {
    throw RuntimeError(path.string() + ": cannot read (" + std::strerror(err) + ")");
  };
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(errno);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(errno);
  if (S_ISDIR(st.st_mode)) fail(EISDIR);
  const auto size = static_cast<std::uint64_t>(st.st_size > 0 ? st.st_size : 0);
  if (file_size) *file_size = size;
  // bytes [at, at + n) of the file, or fewer at its end
  auto read_at = [&](std::uint64_t at, std::uint64_t n) {
    std::string out(static_cast<std::size_t>(std::min(n, at < size ? size - at : 0)), '\0');
    std::size_t got = 0;
    while (got < out.size()) {
      const ssize_t r = ::pread(fd, out.data() + got, out.size() - got, static_cast<off_t>(at + got));
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) fail(errno);
      if (r == 0) break;  // the file shrank meanwhile
      got += static_cast<std::size_t>(r);
    }
    out.resize(got);
    return out;
  };
  const std::size_t top = kind.magic.size() + 4 + 4;  // magic, version, section count
  const std::string head = read_at(0, top + 4 + 8);
  check_magic_and_version(head, what, kind);
  if (head.size() < top + 4 + 8) throw RuntimeError(what + ": truncated at byte " + std::to_string(size));
  ByteReader r(head, 0, what);
  r.bytes(top);
  const std::string_view tag = r.bytes(4);
  const std::uint64_t len = r.u64();
  if (tag != std::string_view(kind.tags[0], 4))
    throw RuntimeError(what + ": section " + printable_tag(tag) + " at byte " + std::to_string(top) +
                       " where " + kind.tags[0] + " comes first");
  const std::uint64_t payload_at = top + 4 + 8;
  if (len > size - payload_at || size - payload_at - len < 4)
    throw RuntimeError(what + ": truncated at byte " + std::to_string(size) + " (section " + kind.tags[0] +
                       " at byte " + std::to_string(top) + " declares " + std::to_string(len) +
                       " payload bytes, " + std::to_string(size - payload_at) + " remain)");
  std::string payload = read_at(payload_at, len + 4);
  if (payload.size() != len + 4)
    throw RuntimeError(what + ": truncated at byte " + std::to_string(payload_at + payload.size()));
  ByteReader tail(payload, payload_at, what);
  tail.bytes(len);
  const std::uint32_t stored = tail.u32();
  payload.resize(len);
  if (crc32(payload.data(), payload.size()) != stored)
    throw RuntimeError(what + ": section " + kind.tags[0] + " checksum mismatch (at byte " +
                       std::to_string(top) + ")");
  return payload;
}

}  // namespace tnm::store_detail
