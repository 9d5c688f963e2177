#include "io/point_index.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "core/error.hpp"

namespace tnm::io_detail {

// An unlinked temporary file of points: positional reads and writes only.
struct PointIndex::File {
  int fd = -1;
  std::string dir;

  File() {
    const char* tmp = std::getenv("TMPDIR");  // a bad TMPDIR is an error, not /tmp
    dir = tmp && *tmp ? tmp : "/tmp";
#ifdef O_TMPFILE
    fd = ::open(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
#endif
    if (fd < 0) {  // a file system without O_TMPFILE: create, then unlink at once
      std::string name = dir + "/tnm-points-XXXXXX";
      fd = ::mkostemp(name.data(), O_CLOEXEC);
      if (fd >= 0) ::unlink(name.c_str());
    }
    if (fd < 0) fail("cannot create a temporary file");
  }
  ~File() {
    if (fd >= 0) ::close(fd);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;

  [[noreturn]] void fail(const char* what) const {
    throw RuntimeError(fmt::format("{}: {} for the index of a point layer ({}; TMPDIR sets the directory)", dir,
                                   what, std::strerror(errno)));
  }
  void write_at(const IndexedPoint* p, std::size_t n, std::uint64_t at) const {
    transfer(const_cast<IndexedPoint*>(p), n, at, true);
  }
  void read_at(IndexedPoint* p, std::size_t n, std::uint64_t at) const { transfer(p, n, at, false); }
  // n points at point offset `at`, in as many pread or pwrite calls as it takes.
  void transfer(IndexedPoint* p, std::size_t n, std::uint64_t at, bool write) const {
    char* b = reinterpret_cast<char*>(p);
    std::size_t left = n * sizeof(IndexedPoint);
    off_t off = static_cast<off_t>(at * sizeof(IndexedPoint));
    while (left > 0) {
      const ssize_t k = write ? ::pwrite(fd, b, left, off) : ::pread(fd, b, left, off);
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) fail(write ? "cannot write" : "cannot read");
      b += k;
      off += k;
      left -= static_cast<std::size_t>(k);
    }
  }
};

namespace {
constexpr std::size_t kChunk = std::size_t{1} << 18;       // points per buffered write or read
constexpr std::uint64_t kPerBucket = 4096;                  // mean points per bucket
constexpr std::uint64_t kMaxBuckets = std::uint64_t{1} << 16;
}  // namespace

PointIndex::Builder::Builder() : file_(std::make_unique<File>()) {}
PointIndex::Builder::~Builder() = default;

void PointIndex::Builder::add(double x, double y, double z, std::int64_t fid, std::uint64_t seq) {
  buffer_.push_back({x, y, z, fid, seq, 0, 0});
  ++count_;
  extent_.expand(x, y);
  if (buffer_.size() == kChunk) flush();
}

void PointIndex::Builder::add_bad(double x, double y, std::int64_t fid, std::uint64_t seq,
                                  const std::string& what) {
  const auto [it, added] = message_index_.try_emplace(what, static_cast<std::uint32_t>(messages_.size() + 1));
  if (added) messages_.push_back(what);
  buffer_.push_back({x, y, 0, fid, seq, it->second, 0});
  ++count_;
  extent_.expand(x, y);
  if (buffer_.size() == kChunk) flush();
}

void PointIndex::Builder::flush() {
  if (buffer_.empty()) return;
  file_->write_at(buffer_.data(), buffer_.size(), count_ - buffer_.size());
  buffer_.clear();
}

int PointIndex::column(double x) const {
  const double c = (x - extent_.min_x) / sx_;
  if (!(c >= 0)) return 0;  // also NaN
  return c >= nx_ ? nx_ - 1 : static_cast<int>(c);
}

int PointIndex::row(double y) const {
  const double r = (y - extent_.min_y) / sy_;
  if (!(r >= 0)) return 0;
  return r >= ny_ ? ny_ - 1 : static_cast<int>(r);
}

std::shared_ptr<const PointIndex> PointIndex::Builder::finish() {
  flush();
  std::shared_ptr<PointIndex> index(new PointIndex);
  index->messages_ = std::move(messages_);
  index->extent_ = extent_;
  const std::uint64_t n = count_;
  // About kPerBucket points a bucket, the buckets about square.
  const std::uint64_t buckets = std::clamp<std::uint64_t>(n / kPerBucket, 1, kMaxBuckets);
  const double w = extent_.empty() ? 0 : extent_.width(), h = extent_.empty() ? 0 : extent_.height();
  int nx = 1, ny = 1;
  if (w > 0 && h > 0) {
    nx = static_cast<int>(std::clamp<double>(std::round(std::sqrt(buckets * w / h)), 1, buckets));
    ny = static_cast<int>(std::clamp<double>(std::ceil(double(buckets) / nx), 1, buckets));
  } else if (w > 0) {
    nx = static_cast<int>(buckets);
  } else if (h > 0) {
    ny = static_cast<int>(buckets);
  }
  index->nx_ = nx;
  index->ny_ = ny;
  index->sx_ = w > 0 ? w / nx : 1;
  index->sy_ = h > 0 ? h / ny : 1;
  const std::size_t nb = static_cast<std::size_t>(nx) * ny;
  auto bucket = [&](const IndexedPoint& p) {
    return static_cast<std::size_t>(index->row(p.y)) * nx + index->column(p.x);
  };

  // Counted, then scattered chunk by chunk: a stable counting sort of each chunk, its
  // runs written at their buckets' cursors, so that a bucket keeps the reading order.
  std::vector<std::uint64_t> offsets(nb + 1, 0);
  std::vector<IndexedPoint> chunk(std::min<std::uint64_t>(n, kChunk)), sorted(chunk.size());
  for (std::uint64_t at = 0; at < n; at += kChunk) {
    const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, n - at));
    file_->read_at(chunk.data(), m, at);
    for (std::size_t i = 0; i < m; ++i) ++offsets[bucket(chunk[i]) + 1];
  }
  for (std::size_t b = 0; b < nb; ++b) offsets[b + 1] += offsets[b];
  auto out = std::make_unique<PointIndex::File>();
  std::vector<std::uint64_t> cursor(offsets.begin(), offsets.end() - 1);
  std::vector<std::uint32_t> local(nb + 1);
  std::vector<std::uint32_t> of(chunk.size());
  for (std::uint64_t at = 0; at < n; at += kChunk) {
    const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, n - at));
    file_->read_at(chunk.data(), m, at);
    std::fill(local.begin(), local.end(), 0);
    for (std::size_t i = 0; i < m; ++i) ++local[(of[i] = static_cast<std::uint32_t>(bucket(chunk[i]))) + 1];
    for (std::size_t b = 0; b < nb; ++b) local[b + 1] += local[b];
    std::vector<std::uint32_t> next(local.begin(), local.end() - 1);
    for (std::size_t i = 0; i < m; ++i) sorted[next[of[i]]++] = chunk[i];
    for (std::size_t b = 0; b < nb; ++b) {
      const std::uint32_t k = local[b + 1] - local[b];
      if (k == 0) continue;
      out->write_at(sorted.data() + local[b], k, cursor[b]);
      cursor[b] += k;
    }
  }
  file_.reset();
  index->file_ = std::move(out);
  index->offsets_ = std::move(offsets);
  return index;
}

PointIndex::~PointIndex() = default;

std::vector<IndexedPoint> PointIndex::in_box(const Box2& box) const {
  std::vector<IndexedPoint> got;
  if (box.empty() || size() == 0 || !box.intersects(extent_)) return got;
  const int c0 = column(box.min_x), c1 = column(box.max_x);
  const int r0 = row(box.min_y), r1 = row(box.max_y);
  std::vector<IndexedPoint> run;
  for (int r = r0; r <= r1; ++r) {
    // A row's buckets c0..c1 are one range of the file.
    const std::uint64_t from = offsets_[static_cast<std::size_t>(r) * nx_ + c0];
    const std::uint64_t to = offsets_[static_cast<std::size_t>(r) * nx_ + c1 + 1];
    for (std::uint64_t at = from; at < to; at += kChunk) {
      const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, to - at));
      run.resize(m);
      file_->read_at(run.data(), m, at);
      for (const IndexedPoint& p : run)
        if (box.contains(p.x, p.y)) got.push_back(p);
    }
  }
  std::sort(got.begin(), got.end(), [](const IndexedPoint& a, const IndexedPoint& b) { return a.seq < b.seq; });
  return got;
}

}  // namespace tnm::io_detail
