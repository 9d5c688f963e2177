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

std::string declares_too_many(std::uint64_t size, std::size_t count_at, std::uint32_t sections,
                              std::uint64_t remain) {
  return "truncated at byte " + std::to_string(size) + " (the header at byte " + std::to_string(count_at) +
         " declares " + std::to_string(sections) + " sections, " + std::to_string(remain) + " bytes remain)";
}

std::string section_beyond_end(std::uint64_t size, std::string_view tag, std::uint64_t at, std::uint64_t len,
                               std::uint64_t remain) {
  return "truncated at byte " + std::to_string(size) + " (section " + printable_tag(tag) + " at byte " +
         std::to_string(at) + " declares " + std::to_string(len) + " payload bytes, " +
         std::to_string(remain) + " remain)";
}

std::string checksum_mismatch(std::string_view tag, std::uint64_t at) {
  return "section " + printable_tag(tag) + " checksum mismatch (at byte " + std::to_string(at) + ")";
}

// The tag as kind.tags spells it (static storage), or null for a tag it does not know.
const char* known_tag(const FileKind& kind, std::string_view tag) {
  for (const char* t : kind.tags)
    if (tag == t) return t;
  return nullptr;
}

// `rest`: the file from `at` (where the trailer should be) to its end.
void check_trailer(std::string_view rest, std::uint64_t at, std::uint32_t file_crc, const std::string& what) {
  ByteReader r(rest, at, what);
  if (r.bytes(sizeof kTrailer) != std::string_view(kTrailer, sizeof kTrailer))
    throw RuntimeError(what + ": expected the trailer at byte " + std::to_string(at) +
                       " (section count or a section length is corrupt)");
  if (r.u32() != file_crc) throw RuntimeError(what + ": file checksum mismatch (trailer)");
  if (r.remaining())
    throw RuntimeError(what + ": " + std::to_string(r.remaining()) +
                       " bytes of trailing garbage after the trailer at byte " + std::to_string(r.offset()));
}

// A file opened for reading, read at offsets (pread). Throws RuntimeError naming the path.
class ReadOnlyFile {
 public:
  explicit ReadOnlyFile(const std::filesystem::path& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) fail(errno);
    struct stat st {};
    const int err = ::fstat(fd_, &st) != 0 ? errno : S_ISDIR(st.st_mode) ? EISDIR : 0;
    if (err) {
      ::close(fd_);
      fail(err);
    }
    size_ = static_cast<std::uint64_t>(st.st_size > 0 ? st.st_size : 0);
  }
  ReadOnlyFile(const ReadOnlyFile&) = delete;
  ReadOnlyFile& operator=(const ReadOnlyFile&) = delete;
  ~ReadOnlyFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  std::uint64_t size() const { return size_; }
  // bytes [at, at + n) of the file, or fewer at its end
  std::string read_at(std::uint64_t at, std::uint64_t n) const {
    std::string out(static_cast<std::size_t>(std::min(n, at < size_ ? size_ - at : 0)), '\0');
    std::size_t got = 0;
    while (got < out.size()) {
      const ssize_t r = ::pread(fd_, out.data() + got, out.size() - got, static_cast<off_t>(at + got));
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) fail(errno);
      if (r == 0) break;  // the file shrank meanwhile
      got += static_cast<std::size_t>(r);
    }
    out.resize(got);
    return out;
  }

 private:
  [[noreturn]] void fail(int err) const {
    throw RuntimeError(path_.string() + ": cannot read (" + std::strerror(err) + ")");
  }
  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

}  // namespace

FramedWriter::FramedWriter(const FileKind& kind, std::size_t reserve, std::optional<std::uint32_t> sections) {
  w_.reserve(reserve);
  w_.bytes(kind.magic.data(), kind.magic.size());
  w_.u32(kind.version);
  w_.u32(sections.value_or(static_cast<std::uint32_t>(kind.tags.size())));
}

FramedStream::FramedStream(const FileKind& kind, std::function<void(std::string_view)> out,
                           std::optional<std::uint32_t> sections)
    : out_(std::move(out)), w_([this](std::string_view b) { take(b); }) {
  w_.bytes(kind.magic.data(), kind.magic.size());
  w_.u32(kind.version);
  w_.u32(sections.value_or(static_cast<std::uint32_t>(kind.tags.size())));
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

std::vector<FoundSection> frame_sections(std::string_view all, const std::string& what,
                                         const FileKind& kind) {
  check_magic_and_version(all, what, kind);
  ByteReader top(all, 0, what);
  top.bytes(kind.magic.size());
  top.u32();  // the version
  const std::size_t count_at = top.offset();
  const std::uint32_t num_sections = top.u32();
  // A truncated file and a corrupt count look alike here; either way nothing is read.
  if (num_sections > top.remaining() / kSectionOverhead)
    top.fail(declares_too_many(all.size(), count_at, num_sections, top.remaining()));

  std::vector<FoundSection> found;
  std::uint32_t file_crc = crc32(all.data(), top.offset());
  for (std::uint32_t i = 0; i < num_sections; ++i) {
    const std::size_t at = top.offset();
    const std::string_view tag = top.bytes(4);
    const std::uint64_t len = top.u64();
    if (len > top.remaining() || top.remaining() - len < 4)
      throw RuntimeError(what + ": " + section_beyond_end(all.size(), tag, at, len, top.remaining()));
    const std::size_t payload_at = top.offset();
    const std::string_view payload = top.bytes(len);
    const std::uint32_t stored = top.u32();
    const std::uint32_t payload_crc = crc32(payload.data(), payload.size());
    if (payload_crc != stored) throw RuntimeError(what + ": " + checksum_mismatch(tag, at));
    // The file's CRC so far, each byte read once: the framing, then the payload's CRC.
    file_crc = crc32(all.data() + at, payload_at - at, file_crc);
    file_crc = crc32_combine(file_crc, payload_crc, len);
    file_crc = crc32(all.data() + payload_at + len, 4, file_crc);
    if (const char* known = known_tag(kind, tag))  // else an optional section this version does not know
      found.push_back({known, {payload, payload_at, true}, at});
  }
  check_trailer(all.substr(top.offset()), top.offset(), file_crc, what);
  return found;
}

std::vector<SectionView> read_sections(std::string_view all, const std::string& what, const FileKind& kind) {
  std::vector<SectionView> sections(kind.tags.size());
  for (const FoundSection& f : frame_sections(all, what, kind)) {
    std::size_t t = 0;
    while (f.tag != kind.tags[t]) ++t;
    if (sections[t].present)
      throw RuntimeError(what + ": section " + std::string(f.tag) + " appears twice (again at byte " +
                         std::to_string(f.header) + ")");
    sections[t] = f.view;
  }
  for (std::size_t t = 0; t < kind.tags.size(); ++t)
    if (!sections[t].present) throw RuntimeError(what + ": missing section " + kind.tags[t]);
  return sections;
}

SectionPrefix read_section_prefix(const std::filesystem::path& path, const std::string& what,
                                  const FileKind& kind,
                                  const std::function<bool(std::string_view tag)>& last) {
  const ReadOnlyFile file(path);
  const std::uint64_t size = file.size();
  const std::size_t top = kind.magic.size() + 4 + 4;  // magic, version, section count
  const std::string head = file.read_at(0, top);
  check_magic_and_version(head, what, kind);
  const auto truncated = [&] { return RuntimeError(what + ": truncated at byte " + std::to_string(size)); };
  if (head.size() < top) throw truncated();
  ByteReader r(head, 0, what);
  r.bytes(kind.magic.size() + 4);
  const std::uint32_t num_sections = r.u32();
  if (num_sections > (size - top) / kSectionOverhead)
    r.fail(declares_too_many(size, top - 4, num_sections, size - top));
  SectionPrefix out;
  std::vector<std::size_t> payload_at;
  std::uint32_t file_crc = crc32(head.data(), head.size());
  std::uint64_t at = top;
  for (std::uint32_t i = 0; i < num_sections; ++i) {
    const std::string framing = file.read_at(at, 12);
    if (framing.size() < 12) throw truncated();
    const std::string_view tag = std::string_view(framing).substr(0, 4);
    ByteReader fr(framing, at, what);
    fr.bytes(4);
    const std::uint64_t len = fr.u64();
    const std::uint64_t remain = size - at - 12;
    if (len > remain || remain - len < 4)
      throw RuntimeError(what + ": " + section_beyond_end(size, tag, at, len, remain));
    std::string body = file.read_at(at + 12, len + 4);
    if (body.size() != len + 4) throw truncated();
    ByteReader br(body, at + 12, what);
    br.bytes(len);
    const std::uint32_t stored = br.u32();
    const std::uint32_t payload_crc = crc32(body.data(), len);
    if (payload_crc != stored) throw RuntimeError(what + ": " + checksum_mismatch(tag, at));
    file_crc = crc32(framing.data(), framing.size(), file_crc);
    file_crc = crc32_combine(file_crc, payload_crc, len);
    file_crc = crc32(body.data() + len, 4, file_crc);
    const char* known = known_tag(kind, tag);
    const std::uint64_t header = at;
    at += 12 + len + 4;
    if (!known) continue;
    body.resize(len);
    out.payloads.push_back(std::move(body));
    out.found.push_back({known, {}, header});
    payload_at.push_back(header + 12);
    // Where the file's sections end anyway, the trailer is checked too (with the
    // section count it must agree with).
    const bool at_end = size - at == sizeof kTrailer + 4;
    if (last(known) && !at_end && i + 1 < num_sections) break;
    if (at_end && i + 1 < num_sections)
      throw RuntimeError(what + ": the header declares " + std::to_string(num_sections) +
                         " sections, the file ends after " + std::to_string(i + 1) + " (at byte " +
                         std::to_string(at) + ")");
    if (i + 1 == num_sections) out.whole = true;
  }
  if (num_sections == 0) out.whole = true;
  if (out.whole) {
    const std::uint64_t left = size - at;
    check_trailer(file.read_at(at, left), at, file_crc, what);
  }
  // The views last: a short payload's bytes move with its string while the vector grows.
  for (std::size_t k = 0; k < out.found.size(); ++k)
    out.found[k].view = {out.payloads[k], payload_at[k], true};
  return out;
}

std::string read_leading_section(const std::filesystem::path& path, const std::string& what,
                                 const FileKind& kind, std::uint64_t* file_size) {
  const ReadOnlyFile file(path);
  const std::uint64_t size = file.size();
  if (file_size) *file_size = size;
  const auto read_at = [&](std::uint64_t at, std::uint64_t n) { return file.read_at(at, n); };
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
