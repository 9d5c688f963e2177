// write_glb: a glTF 2.0 binary through tinygltf (Debian's libtinygltf, linked as a
// shared library, so no TINYGLTF_IMPLEMENTATION here).
#include "export/write_glb.hpp"

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <ostream>
#include <streambuf>

#include "core/error.hpp"
#include "export/output_file.hpp"

namespace tnm {
namespace {

// std::ostream onto an OutputFile, so tinygltf streams the glb straight into the
// temporary file (no third copy of the buffer in memory).
class OutputFileBuf : public std::streambuf {
 public:
  explicit OutputFileBuf(OutputFile& f) : f_(f) {}
  std::uint64_t written() const { return n_; }

 protected:
  int_type overflow(int_type c) override {
    if (c != traits_type::eof()) {
      const char ch = traits_type::to_char_type(c);
      f_.write(&ch, 1);
      ++n_;
    }
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    f_.write(s, static_cast<std::size_t>(n));
    n_ += static_cast<std::uint64_t>(n);
    return n;
  }

 private:
  OutputFile& f_;
  std::uint64_t n_ = 0;
};

// Frame (z up) -> glTF (y up): (x, y, z) -> (x, z, -y), a rotation (det +1), so
// counter-clockwise triangles stay front-facing.
std::array<float, 3> y_up(double x, double y, double z) {
  return {static_cast<float>(x), static_cast<float>(z), static_cast<float>(-y)};
}

Vec3 sub(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double norm(const Vec3& a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }

struct Writer {
  tinygltf::Model model;
  std::vector<unsigned char>& bin;

  Writer() : bin((model.buffers.emplace_back(), model.buffers[0].data)) {}

  // Appends bytes at a 4-byte boundary (glTF requires accessor offsets aligned to
  // their component size) and returns a new buffer view over them.
  int add_view(const void* data, std::size_t bytes, int target) {
    while (bin.size() % 4) bin.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = bin.size();
    v.byteLength = bytes;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    bin.insert(bin.end(), p, p + bytes);
    model.bufferViews.push_back(v);
    return static_cast<int>(model.bufferViews.size() - 1);
  }

  // VEC3 float accessor; min/max are those of the float values written, as the
  // validator checks them exactly.
  int add_vec3(const std::vector<std::array<float, 3>>& v, bool with_bounds) {
    tinygltf::Accessor a;
    a.bufferView = add_view(v.data(), v.size() * sizeof(v[0]), TINYGLTF_TARGET_ARRAY_BUFFER);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = TINYGLTF_TYPE_VEC3;
    a.count = v.size();
    if (with_bounds) {
      a.minValues.assign(3, std::numeric_limits<double>::infinity());
      a.maxValues.assign(3, -std::numeric_limits<double>::infinity());
      for (const auto& p : v)
        for (int i = 0; i < 3; ++i) {
          a.minValues[i] = std::min(a.minValues[i], static_cast<double>(p[i]));
          a.maxValues[i] = std::max(a.maxValues[i], static_cast<double>(p[i]));
        }
    }
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size() - 1);
  }

  // SCALAR indices: unsigned short when every index fits below 65535 (the primitive
  // restart value, which glTF forbids as an index), unsigned int otherwise.
  int add_indices(const std::vector<std::uint32_t>& idx, std::size_t vertices) {
    tinygltf::Accessor a;
    a.type = TINYGLTF_TYPE_SCALAR;
    a.count = idx.size();
    if (vertices < 65535) {
      std::vector<std::uint16_t> s(idx.begin(), idx.end());
      a.bufferView = add_view(s.data(), s.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    } else {
      a.bufferView = add_view(idx.data(), idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    }
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size() - 1);
  }

  int add_material(const std::string& name, std::array<double, 3> rgb, bool unlit) {
    tinygltf::Material m;
    m.name = name;
    m.pbrMetallicRoughness.baseColorFactor = {rgb[0], rgb[1], rgb[2], 1.0};
    m.pbrMetallicRoughness.metallicFactor = 0.0;
    m.pbrMetallicRoughness.roughnessFactor = 1.0;
    if (unlit) m.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
    model.materials.push_back(m);
    return static_cast<int>(model.materials.size() - 1);
  }

  int add_mesh_node(const std::string& name, tinygltf::Primitive prim) {
    tinygltf::Mesh mesh;
    mesh.name = name;
    mesh.primitives.push_back(std::move(prim));
    model.meshes.push_back(std::move(mesh));
    tinygltf::Node node;
    node.name = name;
    node.mesh = static_cast<int>(model.meshes.size() - 1);
    model.nodes.push_back(std::move(node));
    return static_cast<int>(model.nodes.size() - 1);
  }
};

std::array<double, 3> class_colour(NetworkClass c) {
  switch (c) {
    case NetworkClass::river:
      return {0.05, 0.30, 0.90};
    case NetworkClass::lake:
      return {0.20, 0.60, 1.00};
    case NetworkClass::road:
      return {0.90, 0.15, 0.10};
    case NetworkClass::rail:
      return {0.15, 0.15, 0.15};
    case NetworkClass::coast:
      return {0.00, 0.65, 0.60};
    case NetworkClass::other:
      break;
  }
  return {1.00, 0.80, 0.00};
}

}  // namespace

GlbContent glb_content(LevelSurface surface, std::vector<NetworkLines> networks, const GltfFrame& frame,
                       const std::string& what) {
  if (surface.triangles.empty() || surface.vertices.empty())
    throw ConfigError(what + ": level " + std::to_string(surface.level) + " has no triangle to write");
  GlbContent c;
  c.frame = frame.kind();
  c.level = surface.level;
  Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  Vec3 hi{-lo.x, -lo.y, -lo.z};
  for (const Vec3& p : surface.vertices) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  c.center = frame.apply(Vec3{0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), 0.5 * (lo.z + hi.z)}, what);
  c.positions = std::move(surface.vertices);
  frame.apply(c.positions, what);
  c.triangles = std::move(surface.triangles);
  for (NetworkLines& n : networks) frame.apply(n.points, what + ": network " + n.name);
  c.networks = std::move(networks);
  return c;
}

GlbStats write_glb(const GlbContent& c, const GlbMeta& meta, const std::filesystem::path& out) {
  const std::size_t nv = c.positions.size();
  for (const auto& t : c.triangles)
    for (std::uint32_t i : t)
      if (i >= nv)
        throw RuntimeError(out.string() + ": triangle index " + std::to_string(i) + " beyond the " +
                           std::to_string(nv) + " vertices");
  Writer w;
  tinygltf::Model& m = w.model;
  m.asset.version = "2.0";
  m.asset.generator = "tnm";
  tinygltf::Value::Object tnm_extras;
  tnm_extras["level"] = tinygltf::Value(c.level);
  tnm_extras["tolerance"] = tinygltf::Value(meta.tolerance);
  tnm_extras["frame"] = tinygltf::Value(std::string(c.frame == GltfFrame::Kind::ecef ? "ecef" : "local"));
  tnm_extras["crs"] = tinygltf::Value(meta.crs_name);
  tinygltf::Value::Object extras;
  extras["tnm"] = tinygltf::Value(tnm_extras);
  m.asset.extras = tinygltf::Value(extras);

  // Terrain: positions relative to the centre, normals area-weighted (the cross
  // product's length is twice the area) in the same relative frame.
  std::vector<Vec3> rel(nv);
  for (std::size_t i = 0; i < nv; ++i) rel[i] = sub(c.positions[i], c.center);
  std::vector<Vec3> acc(nv);
  for (const auto& t : c.triangles) {
    const Vec3 n = cross(sub(rel[t[1]], rel[t[0]]), sub(rel[t[2]], rel[t[0]]));
    for (std::uint32_t i : t) acc[i] = {acc[i].x + n.x, acc[i].y + n.y, acc[i].z + n.z};
  }
  std::vector<std::array<float, 3>> pos(nv), nrm(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    pos[i] = y_up(rel[i].x, rel[i].y, rel[i].z);
    Vec3 n = acc[i];
    double len = norm(n);
    if (!(len > 0) || !std::isfinite(len)) {
      // Only degenerate triangles around the vertex: "up" (radial in ECEF).
      n = c.frame == GltfFrame::Kind::ecef ? c.positions[i] : Vec3{0, 0, 1};
      len = norm(n);
    }
    nrm[i] = y_up(n.x / len, n.y / len, n.z / len);
  }
  rel = {};
  acc = {};

  tinygltf::Node root;
  root.name = "tnm";
  root.translation = {c.center.x, c.center.z, -c.center.y};
  {
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = w.add_vec3(pos, true);
    prim.attributes["NORMAL"] = w.add_vec3(nrm, false);
    std::vector<std::uint32_t> idx;
    idx.reserve(3 * c.triangles.size());
    for (const auto& t : c.triangles) idx.insert(idx.end(), t.begin(), t.end());
    prim.indices = w.add_indices(idx, nv);
    prim.material = w.add_material("terrain", {0.62, 0.60, 0.50}, false);
    root.children.push_back(w.add_mesh_node("terrain", std::move(prim)));
  }
  GlbStats stats;
  stats.vertices = nv;
  stats.triangles = c.triangles.size();
  bool unlit = false;
  for (const NetworkLines& n : c.networks) {
    const std::size_t segs = n.num_segments();
    if (segs == 0) continue;  // glTF accessors cannot be empty
    std::vector<std::array<float, 3>> lp(n.points.size());
    for (std::size_t i = 0; i < n.points.size(); ++i) {
      const Vec3 r = sub(n.points[i], c.center);
      lp[i] = y_up(r.x, r.y, r.z);
    }
    std::vector<std::uint32_t> idx;
    idx.reserve(2 * segs);
    for (std::size_t l = 0; l < n.num_polylines(); ++l)
      for (std::uint32_t i = n.offsets[l]; i + 1 < n.offsets[l + 1]; ++i) {
        idx.push_back(i);
        idx.push_back(i + 1);
      }
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_LINE;
    prim.attributes["POSITION"] = w.add_vec3(lp, true);
    prim.indices = w.add_indices(idx, lp.size());
    prim.material = w.add_material(n.name, class_colour(n.cls), true);
    root.children.push_back(w.add_mesh_node(n.name, std::move(prim)));
    stats.line_segments += segs;
    unlit = true;
  }
  if (unlit) m.extensionsUsed.push_back("KHR_materials_unlit");
  m.buffers[0].name = "tnm";
  m.nodes.push_back(std::move(root));
  tinygltf::Scene scene;
  scene.nodes.push_back(static_cast<int>(m.nodes.size() - 1));
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  OutputFile f(out);
  OutputFileBuf buf(f);
  std::ostream os(&buf);
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&m, os, false, true) || !os)
    throw RuntimeError(out.string() + ": tinygltf could not serialize the glb");
  f.commit();
  stats.bytes = buf.written();
  return stats;
}

}  // namespace tnm
