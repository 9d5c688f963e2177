#include "store/byte_codec.hpp"

#include "core/error.hpp"

namespace tnm::store_detail {

void ByteReader::fail(const std::string& what) const { throw RuntimeError(context_ + ": " + what); }

void ByteReader::need(std::size_t n) const {
  if (n > remaining()) fail("truncated at byte " + std::to_string(base_ + data_.size()));
}

std::uint64_t ByteReader::count(std::size_t min_element_bytes) {
  const std::size_t at = offset();
  const std::uint64_t n = u64();
  const std::uint64_t fit = min_element_bytes ? remaining() / min_element_bytes : remaining();
  if (n > fit)
    fail("implausible count " + std::to_string(n) + " at byte " + std::to_string(at) + " (only " +
         std::to_string(remaining()) + " bytes remain)");
  return n;
}

}  // namespace tnm::store_detail
