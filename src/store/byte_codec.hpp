#pragma once
// Little-endian byte writer and bounds-checked reader for the tile format (README.md).
// Internal to the store module. The reader never trusts a length it has read: every
// count is checked against the bytes that remain before anything is allocated.
#include <bit>
#include <cstdint>
#include <cstring>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tnm::store_detail {

inline constexpr bool kHostLittleEndian = std::endian::native == std::endian::little;
static_assert(kHostLittleEndian || std::endian::native == std::endian::big,
              "mixed-endian hosts are not supported");

class ByteWriter {
 public:
  ByteWriter() = default;
  // Streaming: the bytes go to sink in chunks of about kChunk (flush() sends the rest);
  // patch_u64, data() and take() are then unavailable.
  explicit ByteWriter(std::function<void(std::string_view)> sink) : sink_(std::move(sink)) {}
  // Counting: nothing is kept, size() is what would have been written.
  static ByteWriter counter() {
    ByteWriter w;
    w.count_only_ = true;
    return w;
  }
  void flush() {
    if (!sink_ || buf_.empty()) return;
    sink_(buf_);
    sent_ += buf_.size();
    buf_.clear();
  }
  void u8(std::uint8_t v) {
    const char c = static_cast<char>(v);
    bytes(&c, 1);
  }
  void u32(std::uint32_t v) { put_le(v); }
  void u64(std::uint64_t v) { put_le(v); }
  void i64(std::int64_t v) { put_le(static_cast<std::uint64_t>(v)); }
  void f64(double v) { put_le(std::bit_cast<std::uint64_t>(v)); }  // bit-exact, NaN payloads too
  void bytes(const void* p, std::size_t n) {
    if (count_only_) {
      counted_ += n;
      return;
    }
    if (sink_ && buf_.size() + n > kChunk) {
      flush();
      if (n >= kChunk) {  // a large array goes out directly, not through the buffer
        sink_(std::string_view(static_cast<const char*>(p), n));
        sent_ += n;
        return;
      }
    }
    buf_.append(static_cast<const char*>(p), n);
  }
  void str(std::string_view s) {
    u64(s.size());
    bytes(s.data(), s.size());
  }
  // u64 count, then the elements little endian (T: an unsigned integer or double).
  template <class T>
  void array(std::span<const T> a) {
    u64(a.size());
    if constexpr (kHostLittleEndian) {
      bytes(a.data(), a.size() * sizeof(T));
    } else {
      for (const T& v : a) put_le(to_bits(v));
    }
  }
  void patch_u64(std::size_t at, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) buf_[at + i] = static_cast<char>((v >> (8 * i)) & 0xFF);
  }
  std::size_t size() const { return counted_ + sent_ + buf_.size(); }
  const char* data() const { return buf_.data(); }
  void reserve(std::size_t n) { buf_.reserve(n); }
  std::string take() { return std::move(buf_); }

 private:
  template <class T>
  static auto to_bits(T v) {
    if constexpr (std::is_same_v<T, double>)
      return std::bit_cast<std::uint64_t>(v);
    else
      return v;
  }
  template <class U>
  void put_le(U v) {
    char b[sizeof(U)];
    for (std::size_t i = 0; i < sizeof(U); ++i) b[i] = static_cast<char>((v >> (8 * i)) & 0xFF);
    bytes(b, sizeof(U));
  }
  static constexpr std::size_t kChunk = std::size_t{1} << 20;
  std::string buf_;
  std::function<void(std::string_view)> sink_;
  bool count_only_ = false;
  std::size_t counted_ = 0, sent_ = 0;
};

// Reads data[0, size) that starts at absolute byte `base` of the file; errors are
// thrown as RuntimeError prefixed with `context` ("tiles/0_0.tnt: section NETW").
class ByteReader {
 public:
  ByteReader(std::string_view data, std::size_t base, std::string context)
      : data_(data), base_(base), context_(std::move(context)) {}

  std::uint8_t u8() {
    need(1);
    return static_cast<std::uint8_t>(data_[pos_++]);
  }
  std::uint32_t u32() { return get_le<std::uint32_t>(); }
  std::uint64_t u64() { return get_le<std::uint64_t>(); }
  std::int64_t i64() { return static_cast<std::int64_t>(get_le<std::uint64_t>()); }
  double f64() { return std::bit_cast<double>(get_le<std::uint64_t>()); }
  std::string_view bytes(std::size_t n) {
    need(n);
    std::string_view v = data_.substr(pos_, n);
    pos_ += n;
    return v;
  }
  std::string str() { return std::string(bytes(count(1))); }

  // Reads a u64 count of elements of at least `min_element_bytes` each and refuses it
  // unless that many elements fit in the remaining bytes.
  std::uint64_t count(std::size_t min_element_bytes);

  template <class T>
  void array(std::vector<T>& out) {
    const std::uint64_t n = count(sizeof(T));
    out.resize(n);
    if constexpr (kHostLittleEndian) {
      if (n) std::memcpy(out.data(), data_.data() + pos_, n * sizeof(T));
      pos_ += n * sizeof(T);
    } else {
      for (auto& v : out) {
        if constexpr (std::is_same_v<T, double>)
          v = f64();
        else
          v = get_le<T>();
      }
    }
  }

  std::size_t remaining() const { return data_.size() - pos_; }
  std::size_t offset() const { return base_ + pos_; }  // absolute byte offset in the file
  const std::string& context() const { return context_; }
  [[noreturn]] void fail(const std::string& what) const;

 private:
  void need(std::size_t n) const;
  template <class U>
  U get_le() {
    need(sizeof(U));
    U v = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i)
      v |= static_cast<U>(static_cast<unsigned char>(data_[pos_ + i])) << (8 * i);
    pos_ += sizeof(U);
    return v;
  }

  std::string_view data_;
  std::size_t base_ = 0, pos_ = 0;
  std::string context_;
};

}  // namespace tnm::store_detail
