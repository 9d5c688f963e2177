#pragma once
// Decimator: the working state from which the level hierarchy is peeled, one level per
// call of run_level (DESIGN.md section 4; the algorithm is described in decimator.cpp).
// It owns a copy of the surface as flat half-edge arrays (dead triangles marked,
// compacted after each level), the samples (every vertex of the finest level) as
// contiguous ranges per triangle, the link chains (LinkTracker) and the candidate
// queue (BucketQueue, or CollapseQueue for target_percent levels). Single-threaded; no
// allocation per collapse beyond amortised growth of reused scratch buffers.
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "core/geometry.hpp"
#include "decimate/bucket_queue.hpp"
#include "decimate/collapse_queue.hpp"
#include "decimate/fast_predicates.hpp"
#include "decimate/link_tracker.hpp"
#include "model/level.hpp"
#include "model/mesh.hpp"

namespace tnm {

struct LevelOutcome {
  std::size_t collapses = 0;
  std::size_t flips = 0;
  double max_error = 0;        // max |z - surface| over every sample at the end (m)
  double rmse = 0;             // root mean square of it over every finest vertex (m)
  double max_link_offset = 0;  // largest 2D offset of an original link vertex, this level (m)
  // Forced removals (run_level's `force`) that could not be made within eps: the vertex
  // is kept (vetoed), so the caller must keep it in every tile that shares it.
  std::vector<VertexId> vetoed;
};

// The Decimator between two levels (after compact_mesh), without what its constructor
// derives again from the same finest mesh, points, chains and locks: a checkpoint that
// resumes the hierarchy with the next level (build_levels' LevelCheckpoint).
struct DecimatorState {
  std::vector<VertexId> origins;  // the current surface, compact
  std::vector<HalfEdgeId> twins;
  std::vector<std::uint8_t> flags;
  std::vector<VertexId> live;      // the vertices still in the surface, ascending
  std::vector<HalfEdgeId> out;     // per live vertex: its outgoing half-edge
  std::vector<VertexId> samples;   // every triangle's samples, in triangle order
  std::vector<std::uint32_t> sample_counts;  // per triangle
  LinkTracker::State links;
  friend bool operator==(const DecimatorState&, const DecimatorState&) = default;
};

// The shortest squared edge length of a mesh given by its origins (1 if none is > 0).
double shortest_edge2(std::span<const VertexId> origins, std::span<const Vec3> points);

class Decimator {
 public:
  // finest: a valid triangulated disk over points (taken over: its arrays become the
  // Decimator's); chains: its link chains (one LinkChains per network); locked[v] != 0
  // marks vertices that are never removed. points is referenced, not copied: it must
  // stay unchanged while the Decimator lives.
  // min_len2: the finest mesh's shortest squared edge length, which scales the queue's
  // length classes (0: taken from `finest`; give it when `finest` is a coarsening, or
  // empty before restore()).
  Decimator(Mesh finest, std::span<const Vec3> points, std::span<const LinkChains> chains,
            std::vector<std::uint8_t> locked, double min_len2 = 0);

  // Half-edge collapses in order of the error they cause until none within eps (vertical)
  // and delta (horizontal, links) is legal or live_vertices() <= target_vertices
  // (0 = no target), then Delaunay flips that keep every sample within eps.
  //
  // First, each vertex of `force` (boundary vertices on a straight stretch of the
  // outline, off every link, normally locked: a tile's border vertices that the border's
  // keep-set drops at this level) is removed by a half-edge collapse along the outline
  // into one of its two outline neighbours, the one with the smaller error; when
  // neither is legal or within eps the vertex stays and is reported in `vetoed`.
  LevelOutcome run_level(double eps, double delta, std::size_t target_vertices,
                         std::span<const VertexId> force = {});

  // Samples of a surface that is already a coarsening of the finest level (the
  // constructor's mesh, e.g. lattice_start's): the removed vertices, each triangle's in
  // one range (ranges in triangle order, its worst sample first), counts per triangle.
  // Every sample must lie in its triangle and within the first level's eps; call before
  // the first run_level. Throws RuntimeError if the sizes do not fit.
  void set_samples(std::span<const VertexId> samples, std::span<const std::uint32_t> counts);

  // The current surface as a compact Mesh (also compacts the working arrays).
  Mesh compact_mesh();
  // The state right after compact_mesh(), and its restoration into a Decimator built
  // from the same finest mesh, points, chains and locks (checked only for sizes: the
  // caller keys checkpoints by a hash of those inputs).
  DecimatorState state() const;
  void restore(DecimatorState s);
  std::vector<LinkChains> chains() const { return links_.chains(); }
  std::size_t live_vertices() const { return live_; }
  bool alive(VertexId v) const { return alive_[v] != 0; }

 private:
  struct Target {
    std::uint32_t j;  // index into ring_
    double lb;        // error of u alone against the new fan
    double len2;
  };
  struct Assign {
    VertexId p;       // sample (a finest vertex; its position is xyz_[p])
    std::uint32_t k;  // wedge of the new fan (or side of a flip) holding it
    // Its error there, rounded to float: it only picks the sample a range puts first
    // (every check reads all samples, so their order changes no result), and a star of
    // a flat region holds a large share of the tile's samples.
    float e;
  };
  static HalfEdgeId next(HalfEdgeId h) { return Mesh::next(h); }
  static HalfEdgeId prev(HalfEdgeId h) { return Mesh::prev(h); }

  bool gather_ring(VertexId u);
  bool candidate_targets(VertexId u);
  bool cheap_key(VertexId u, double* err, double* len2);
  bool full_targets(VertexId u);
  bool link_ok(VertexId u, std::uint32_t j);
  bool in_ring(VertexId w) const;
  void build_fan(std::uint32_t j);
  bool fan_ccw(const Vec3& v) const;
  std::uint32_t locate(const Vec3& v, const Vec3& p, std::uint32_t k0) const;
  bool in_wedge(const Vec3& v, std::uint32_t k, const Vec3& p) const;
  double error_in_wedge(const Vec3& v, std::uint32_t k, const Vec3& p) const;
  double lower_bound(VertexId u, std::uint32_t j);
  std::uint32_t start_wedge(std::uint32_t i, std::uint32_t j) const;
  double exact_cost(VertexId u, std::uint32_t j, double limit, std::vector<Assign>& out);
  bool pop_and_collapse(VertexId u);
  bool force_remove(VertexId u);
  bool remove_by_ears(VertexId u);
  bool star_by_min_max(VertexId u);
  void gather_star_samples(VertexId u);
  double pool_error(const Vec3& a, const Vec3& b, const Vec3& c, double limit) const;
  bool edge_exists(VertexId a, VertexId b) const;
  void collapse(VertexId u, std::uint32_t j, const std::vector<Assign>& assign);
  void fix_out(VertexId x, HalfEdgeId hint);
  void retire(VertexId u);
  void evaluate(VertexId u);
  std::size_t restore_delaunay();
  bool try_flip(HalfEdgeId h);
  struct SampleErrors {
    double max = 0, rmse = 0;
  };
  SampleErrors sample_errors() const;
  void debug_check(const char* where);

  // Surface: triangle t = half-edges 3t..3t+2 (CCW), as in Mesh.
  std::span<const Vec3> xyz_;  // the caller's points (never copied: a tile's largest array)
  std::vector<VertexId> org_;
  std::vector<HalfEdgeId> twn_;
  std::vector<std::uint8_t> flg_;
  std::vector<std::uint8_t> dead_;  // per triangle
  std::vector<HalfEdgeId> out_;     // per vertex: an outgoing half-edge, the boundary one if any
  std::vector<std::uint8_t> alive_, locked_;
  std::size_t live_ = 0;
  // Samples: every finest vertex; a removed one is kept (as its id: xyz_ keeps every
  // position) by the triangle holding it. Each triangle's samples are one contiguous
  // range of sbuf_ (its worst sample first); an operation rewrites a triangle's range in
  // place when the new samples are no more than the old, else appends a new one. Unused
  // room is garbage, compacted away when the buffer is full (and after each level).
  std::unique_ptr<VertexId[]> sbuf_, sspare_;      // capacity scapacity_ each; sspare_: compaction target
  std::size_t ssize_ = 0, scapacity_ = 0;          // used slots of sbuf_
  std::vector<std::uint32_t> sbeg_, scnt_;         // per triangle
  std::vector<std::uint32_t> sbeg2_, scnt2_;
  std::size_t slive_ = 0;  // samples held
  void store_samples(std::span<const Assign> samples, std::span<const TriangleId> tri_of_k);
  void compact_samples(std::span<const TriangleId> order);
  LinkTracker links_;
  // The candidate queue: error bands of eps / kBands in a BucketQueue when eps is
  // finite, exact keys in a binary heap otherwise (target_percent levels).
  bool banded_ = false;
  BucketQueue buckets_;
  CollapseQueue heap_;
  void queue_set(VertexId v, double err, double len2) {
    if (banded_)
      buckets_.set(v, bucket(err, len2));
    else
      heap_.set(v, err, len2);
  }
  void queue_remove(VertexId v) { banded_ ? buckets_.remove(v) : heap_.remove(v); }
  bool queue_contains(VertexId v) const { return banded_ ? buckets_.contains(v) : heap_.contains(v); }
  bool queue_empty() const { return banded_ ? buckets_.empty() : heap_.empty(); }
  VertexId queue_top() { return banded_ ? buckets_.top() : heap_.top(); }
  // Per vertex: the ring index of the neighbour whose exact collapse cost is the queue
  // key, kNoTarget if the key is a lower bound or stale, kPlaceholder for the first
  // level's initial key (run_level).
  static constexpr std::uint8_t kNoTarget = 0xff, kPlaceholder = 0xfe;
  std::size_t levels_run_ = 0;
  std::vector<std::uint8_t> target_;
  double eps_ = 0, delta_ = 0, max_offset_ = 0;
  double band_scale_ = 0;  // band of an error: floor(err * band_scale_)
  double min_len2_ = 0;    // shortest squared edge length of the finest mesh
  std::uint32_t band(double err) const;
  std::uint32_t bucket(double err, double len2) const;

  // Scratch of the vertex under evaluation.
  std::vector<VertexId> ring_;       // neighbours, counter-clockwise
  std::vector<HalfEdgeId> ring_he_;  // ring_he_[i]: u -> ring_[i] (star triangle i), kNone for a boundary end
  std::vector<std::uint8_t> ring_flag_;
  std::uint32_t ring_n_ = 0;  // ring size (the arrays above are capacity)
  // The ring twice over (positions and star triangles), so a fan is a window into it.
  std::vector<Vec3> rxyz2_;
  std::vector<TriangleId> rtri2_;
  bool ring_boundary_ = false;
  std::uint32_t link_slot_ = kNone;
  std::uint32_t c0_ = kNone, c1_ = kNone;  // ring indices of u's constrained edges
  std::vector<std::uint32_t> cand_;
  std::vector<Target> targets_;
  // New fan around the target ring_[j]: wedge k is (v, F[k], F[k+1]) with F the window
  // rxyz2_[fan_off_ ..], fan_n_ points, and takes the place of star triangle rtri2_[fan_off_ + k].
  std::uint32_t fan_off_ = 0, fan_n_ = 0;
  std::vector<Plane> planes_;
  std::vector<Vec3> rays_;  // fan point minus v, per ray
  std::vector<Assign> assign_, best_assign_;
  std::vector<VertexId> ring_copy_;
  std::vector<HalfEdgeId> flip_stack_;
  std::vector<std::uint64_t> flip_queued_;  // bit per half-edge
  bool queued(HalfEdgeId h) const { return (flip_queued_[h / 64] >> (h % 64)) & 1; }
  void set_queued(HalfEdgeId h, bool on) {
    const std::uint64_t bit = std::uint64_t{1} << (h % 64);
    flip_queued_[h / 64] = on ? flip_queued_[h / 64] | bit : flip_queued_[h / 64] & ~bit;
  }
  std::vector<Assign> flip_side_;
  std::vector<std::uint32_t> worst_, wcount_, wpos_;  // per wedge, while storing samples
  // remove_by_ears scratch
  std::vector<std::uint32_t> ear_poly_;
  std::vector<std::array<std::uint32_t, 3>> ear_tris_;
  std::vector<Assign> ear_pool_, ear_keep_;
  std::vector<Plane> ear_planes_;
  std::vector<HalfEdgeId> ear_outer_twin_;
  std::vector<std::uint8_t> ear_outer_flag_;
  std::vector<TriangleId> ear_slot_;
  std::vector<std::pair<std::uint64_t, HalfEdgeId>> ear_diagonals_;
};

}  // namespace tnm
