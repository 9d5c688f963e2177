#pragma once
// The framing shared by the store's binary files (tile .tnt, border .tnb): magic,
// u32 version, u32 section count, sections (tag, u64 length, payload, u32 CRC-32) and
// the trailer ("TNMEND\0\0" + CRC-32 of everything before it). Layout and the messages
// a reader gives: store/README.md. Internal to the store module.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/checksum.hpp"
#include "store/byte_codec.hpp"

namespace tnm::store_detail {

// What distinguishes one file kind from another.
struct FileKind {
  const char* noun;                   // "tile": "not a tnm tile file (bad magic)"
  std::array<char, 8> magic;          // first 8 bytes
  std::uint32_t version;              // the one version this tnm reads
  std::span<const char* const> tags;  // the sections it knows; unless the kind says
                                      // otherwise each is required once, in this order
};

class FramedWriter {
 public:
  // Writes the magic, the version and the section count (kind.tags.size(), or
  // `sections` for a kind whose sections repeat).
  FramedWriter(const FileKind& kind, std::size_t reserve,
               std::optional<std::uint32_t> sections = std::nullopt);

  // Appends one section: fn(ByteWriter&) writes its payload.
  template <class Fn>
  void section(const char* tag, Fn&& fn) {
    w_.bytes(tag, 4);
    const std::size_t len_at = w_.size();
    w_.u64(0);
    const std::size_t start = w_.size();
    fn(w_);
    const std::size_t len = w_.size() - start;
    w_.patch_u64(len_at, len);
    w_.u32(crc32(w_.data() + start, len));
  }

  // Appends the trailer and returns the file's bytes.
  std::string finish();

 private:
  ByteWriter w_;
};

// The bytes FramedWriter makes, sent to `out` in chunks instead of held: the caller
// gives each section's payload size (measured with ByteWriter::counter()) and the
// payload is streamed; the section and file checksums are computed on the way.
class FramedStream {
 public:
  // Sends the magic, the version and the section count (as FramedWriter's).
  FramedStream(const FileKind& kind, std::function<void(std::string_view)> out,
               std::optional<std::uint32_t> sections = std::nullopt);
  FramedStream(const FramedStream&) = delete;
  FramedStream& operator=(const FramedStream&) = delete;

  template <class Fn>
  void section(const char* tag, std::uint64_t size, Fn&& fn) {
    w_.bytes(tag, 4);
    w_.u64(size);
    w_.flush();
    in_payload_ = true;
    section_crc_ = 0;
    const std::size_t start = w_.size();
    fn(w_);
    w_.flush();
    in_payload_ = false;
    if (w_.size() - start != size) size_changed(tag);
    file_crc_ = crc32_combine(file_crc_, section_crc_, size);
    w_.u32(section_crc_);
  }
  // Sends the trailer; returns the CRC of the whole file.
  std::uint32_t finish();
  // The size of a file of `kind` whose sections' payloads have these sizes.
  static std::uint64_t file_size(const FileKind& kind, std::span<const std::uint64_t> payloads);

 private:
  [[noreturn]] static void size_changed(const char* tag);
  void take(std::string_view bytes);
  std::function<void(std::string_view)> out_;
  ByteWriter w_;
  std::uint32_t file_crc_ = 0, section_crc_ = 0;
  bool in_payload_ = false;
};

struct SectionView {
  std::string_view payload;
  std::size_t offset = 0;  // absolute offset of the payload in the file
  bool present = false;
};

// One section as found in a file: its tag, its payload and where the section starts.
struct FoundSection {
  std::string_view tag;
  SectionView view;
  std::size_t header = 0;  // absolute offset of the section's tag
};

// Checks the magic, version, every section's framing and CRC, the trailer and the file
// CRC. Returns the sections of kind.tags in file order (sections with unknown tags are
// skipped after their CRC is checked). Throws RuntimeError prefixed with `what`.
std::vector<FoundSection> frame_sections(std::string_view bytes, const std::string& what,
                                         const FileKind& kind);

// frame_sections, and every section of kind.tags present exactly once. Returns one view
// per tag of kind.tags, in that order.
std::vector<SectionView> read_sections(std::string_view bytes, const std::string& what, const FileKind& kind);

// The sections at a file's start, read one after the other (pread) until `last` says
// the one just read is the last wanted, or the file's sections end: the magic, version,
// the sections' framing and CRCs are checked, and when every section was read the
// trailer and the file CRC too. The other sections are never read. Unknown tags are
// skipped as in frame_sections. Throws RuntimeError prefixed with `what`, with
// frame_sections' messages.
struct SectionPrefix {
  std::vector<std::string> payloads;  // one per section in `found`, which views them
  std::vector<FoundSection> found;
  bool whole = false;  // every section was read (and the trailer checked)
};
SectionPrefix read_section_prefix(const std::filesystem::path& path, const std::string& what,
                                  const FileKind& kind,
                                  const std::function<bool(std::string_view tag)>& last);

// The payload of a file's first section (its tag must be kind.tags[0]), read from the
// file's start without reading the rest: the magic, version, the section's framing and
// its CRC are checked, not the other sections or the trailer. *file_size: the file's
// size. Throws RuntimeError prefixed with `what`, with read_sections' messages.
std::string read_leading_section(const std::filesystem::path& path, const std::string& what,
                                 const FileKind& kind, std::uint64_t* file_size);

// Decodes one section with fn(ByteReader&) and refuses bytes fn left unread. Errors
// are prefixed "<what>: section <tag>".
template <class Fn>
void decode_section(const SectionView& s, const std::string& what, const char* tag, Fn&& fn) {
  ByteReader r(s.payload, s.offset, what + ": section " + tag);
  fn(r);
  if (r.remaining())
    r.fail(std::to_string(r.remaining()) + " unexpected bytes at the end of the payload (byte " +
           std::to_string(r.offset()) + ")");
}

// An enum stored as a u8 with the largest valid value `max`.
template <class E>
E read_enum(ByteReader& r, std::uint8_t max, const char* what) {
  const std::size_t at = r.offset();
  const std::uint8_t v = r.u8();
  if (v > max)
    r.fail("unknown " + std::string(what) + " " + std::to_string(v) + " at byte " + std::to_string(at));
  return static_cast<E>(v);
}

}  // namespace tnm::store_detail
