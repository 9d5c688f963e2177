#include "io/crs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "io/gdal_support.hpp"

namespace tnm {

using io_detail::GdalErrorCapture;
using io_detail::parse_srs;

std::string resolve_crs(const std::string& spec, const std::string& what) {
  io_detail::ensure_gdal();
  OGRSpatialReference srs;
  {
    GdalErrorCapture errors;
    const char* options[] = {"ALLOW_NETWORK_ACCESS=NO", nullptr};
    if (spec.empty() || srs.SetFromUserInput(spec.c_str(), options) != OGRERR_NONE) {
      throw ConfigError(fmt::format("{}: cannot resolve CRS '{}' (expected EPSG:n, WKT or a PROJ string){}",
                                    what, spec, errors.suffix()));
    }
  }
  try {
    return io_detail::to_wkt2(srs);
  } catch (const InputError& e) {
    throw ConfigError(fmt::format("{}: {}", what, e.what()));
  }
}

bool is_geographic(const std::string& wkt) { return parse_srs(wkt, "CRS").IsGeographic() != 0; }

bool is_local(const std::string& wkt) {
  const OGRSpatialReference srs = parse_srs(wkt, "CRS");
  // GDAL reports an ENGCRS (WKT2) as well as a LOCAL_CS (WKT1) through IsLocal().
  return srs.IsLocal() != 0;
}

std::string crs_name(const std::string& wkt) {
  const OGRSpatialReference srs = parse_srs(wkt, "CRS");
  std::string name = srs.GetName() ? srs.GetName() : "unnamed CRS";
  const char* auth = srs.GetAuthorityName(nullptr);
  const char* code = srs.GetAuthorityCode(nullptr);
  if (auth && code) name += fmt::format(" ({}:{})", auth, code);
  return name;
}

namespace {

// IsSame() ignores the names of engineering CRSs, but two local grids are only the
// same if they are the same grid: compare names as well.
bool same_srs(const OGRSpatialReference& a, const OGRSpatialReference& b) {
  if (!a.IsSame(&b)) return false;
  if (a.IsLocal() || b.IsLocal()) {
    const std::string na = a.GetName() ? a.GetName() : "", nb = b.GetName() ? b.GetName() : "";
    return a.IsLocal() && b.IsLocal() && na == nb;
  }
  return true;
}

}  // namespace

bool same_crs(const std::string& a, const std::string& b) {
  if (a == b) return true;
  return same_srs(parse_srs(a, "CRS"), parse_srs(b, "CRS"));
}

struct Transform::Impl {
  std::unique_ptr<OGRCoordinateTransformation> ct;
  std::string src_name, dst_name;
};

Transform::Transform(const std::string& src_wkt, const std::string& dst_wkt, const std::string& what) {
  const std::string who = what.empty() ? std::string("transform") : what;
  OGRSpatialReference src = parse_srs(src_wkt, who + ": source CRS");
  OGRSpatialReference dst = parse_srs(dst_wkt, who + ": target CRS");
  if (src_wkt == dst_wkt || same_srs(src, dst)) return;  // identity: impl_ stays null
  const auto name = [](const OGRSpatialReference& s) {
    std::string n = s.GetName() ? s.GetName() : "unnamed CRS";
    if (s.GetAuthorityName(nullptr) && s.GetAuthorityCode(nullptr))
      n += fmt::format(" ({}:{})", s.GetAuthorityName(nullptr), s.GetAuthorityCode(nullptr));
    return n;
  };
  if (src.IsLocal() || dst.IsLocal()) {
    throw InputError(
        fmt::format("{}: cannot reproject from '{}' to '{}': a local engineering CRS has no datum and "
                    "cannot be reprojected; set crs: to the same CRS as the input",
                    who, name(src), name(dst)));
  }
  GdalErrorCapture errors;
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&src, &dst));
  if (!ct) {
    throw InputError(fmt::format("{}: no coordinate operation from '{}' to '{}'{}", who, name(src), name(dst),
                                 errors.suffix()));
  }
  impl_ = std::make_unique<Impl>(Impl{std::move(ct), name(src), name(dst)});
}

Transform::~Transform() = default;
Transform::Transform(Transform&&) noexcept = default;
Transform& Transform::operator=(Transform&&) noexcept = default;

void Transform::apply(std::span<double> x, std::span<double> y, const std::string& what) const {
  if (!impl_) return;
  if (x.size() != y.size()) throw RuntimeError(what + ": transform of arrays of different sizes");
  GdalErrorCapture errors;
  // OGR takes int counts: go in chunks, keeping each chunk's input to name a failure.
  constexpr std::size_t kChunk = 1 << 16;
  std::vector<int> ok;
  std::vector<double> in_x, in_y;
  for (std::size_t start = 0; start < x.size(); start += kChunk) {
    const std::size_t n = std::min(kChunk, x.size() - start);
    ok.assign(n, 0);
    in_x.assign(x.begin() + start, x.begin() + start + n);
    in_y.assign(y.begin() + start, y.begin() + start + n);
    impl_->ct->Transform(static_cast<int>(n), x.data() + start, y.data() + start, nullptr, nullptr,
                         ok.data());
    for (std::size_t i = 0; i < n; ++i) {
      if (!ok[i] || !std::isfinite(x[start + i]) || !std::isfinite(y[start + i])) {
        throw InputError(fmt::format("{}: cannot transform point ({}, {}) from '{}' to '{}'{}", what, in_x[i],
                                     in_y[i], impl_->src_name, impl_->dst_name, errors.suffix()));
      }
    }
  }
}

std::size_t Transform::try_apply(std::span<double> x, std::span<double> y, std::span<char> ok) const {
  if (x.size() != y.size() || x.size() != ok.size())
    throw RuntimeError("transform of arrays of different sizes");
  std::fill(ok.begin(), ok.end(), char{1});
  if (!impl_) return 0;
  GdalErrorCapture errors;
  constexpr std::size_t kChunk = 1 << 16;
  std::vector<int> good;
  std::size_t failed = 0;
  for (std::size_t start = 0; start < x.size(); start += kChunk) {
    const std::size_t n = std::min(kChunk, x.size() - start);
    good.assign(n, 0);
    impl_->ct->Transform(static_cast<int>(n), x.data() + start, y.data() + start, nullptr, nullptr,
                         good.data());
    for (std::size_t i = 0; i < n; ++i) {
      if (!good[i] || !std::isfinite(x[start + i]) || !std::isfinite(y[start + i])) {
        ok[start + i] = 0;
        x[start + i] = y[start + i] = std::numeric_limits<double>::quiet_NaN();
        ++failed;
      }
    }
  }
  return failed;
}

Vec2 Transform::apply(Vec2 p, const std::string& what) const {
  if (!impl_) return p;
  double x = p.x, y = p.y;
  apply(std::span<double>(&x, 1), std::span<double>(&y, 1), what);
  return {x, y};
}

Box2 Transform::apply_bounds(const Box2& box, const std::string& what) const {
  if (!impl_ || box.empty()) return box;
  GdalErrorCapture errors;
  Box2 out;
  if (!impl_->ct->TransformBounds(box.min_x, box.min_y, box.max_x, box.max_y, &out.min_x, &out.min_y,
                                  &out.max_x, &out.max_y, 21) ||
      !std::isfinite(out.min_x) || !std::isfinite(out.max_x) || !std::isfinite(out.min_y) ||
      !std::isfinite(out.max_y)) {
    throw InputError(fmt::format("{}: cannot transform the extent {}..{}, {}..{} from '{}' to '{}'{}", what,
                                 box.min_x, box.max_x, box.min_y, box.max_y, impl_->src_name, impl_->dst_name,
                                 errors.suffix()));
  }
  return out;
}

}  // namespace tnm
