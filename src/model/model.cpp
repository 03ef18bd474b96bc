#include "hulk/model/model.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <limits>

#include "hulk/common/error.hpp"
#include "hulk/common/parallel.hpp"
#include "hulk/soup/volume.hpp"

namespace hulk {
namespace {

// Squared distance from p to a box, rounded (relative error a few ulp). Only used to skip whole
// parts, with a margin far above that error, so every decision is still the exact predicate's.
double box_distance2(const Box3& b, Vec3 p) {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    double d = std::max({b.lo[i] - p[i], 0.0, p[i] - b.hi[i]});
    d2 += d * d;
  }
  return d2;
}

}  // namespace

SolidPart::SolidPart(TriangleSoup soup)
    : soup_(std::make_shared<const TriangleSoup>(std::move(soup))), bbox_(soup_->bbox()) {}

const TriangleSoup& SolidPart::soup() const {
  if (!soup_) throw std::logic_error("solid part holds no soup (default-constructed)");
  return *soup_;
}

const BspTree& SolidPart::bsp() const {
  if (!bsp_) throw std::logic_error("solid part '" + soup().name + "': BSP tree not built");
  return *bsp_;
}

const SurfaceIndex& SolidPart::surface() const {
  if (!surface_)
    throw std::logic_error("solid part '" + soup().name + "': no surface index (model built without surfaces)");
  return *surface_;
}

void SolidPart::build(const BspOptions& options, bool surface) {
  if (!bsp_) bsp_ = std::make_unique<BspTree>(BspTree::build(soup(), options));
  if (surface && !surface_) surface_ = std::make_unique<SurfaceIndex>(soup_);
}

double soup_volume(const TriangleSoup& soup) { return soup::rounded_volume(soup.points, soup.triangles); }

double soup_area(const TriangleSoup& soup) {
  double sum = 0;
  for (std::size_t t = 0; t < soup.size(); ++t) {
    Vec3 n = cross(soup.corner(t, 1) - soup.corner(t, 0), soup.corner(t, 2) - soup.corner(t, 0));
    sum += 0.5 * std::sqrt(dot(n, n));
  }
  return sum;
}

std::size_t Solid::triangles() const {
  std::size_t n = 0;
  for (const auto& p : parts) n += p.soup().size();
  return n;
}

Model Model::from_solids(std::vector<SolidInput> solids, const ModelOptions& options, int background) {
  Model m;
  m.background_ = background;
  for (std::size_t i = 0; i < solids.size(); ++i) {
    Solid solid;
    solid.name = solids[i].name.empty() ? "solid" + std::to_string(i + 1) : solids[i].name;
    solid.material = solids[i].material >= 0 ? solids[i].material : static_cast<int>(i) + 1;
    for (auto& soup : solids[i].parts) {
      solid.volume += soup::rounded_volume(soup.points, soup.triangles);
      solid.parts.emplace_back(std::move(soup));
    }
    m.solids_.push_back(std::move(solid));
  }
  m.finish(options);
  return m;
}

Model Model::from_soups(std::vector<TriangleSoup> soups, std::vector<int> materials,
                        const ModelOptions& options, int background) {
  std::vector<SolidInput> in;
  for (std::size_t i = 0; i < soups.size(); ++i) {
    SolidInput s;
    s.name = soups[i].name;
    s.material = i < materials.size() ? materials[i] : -1;
    s.parts.push_back(std::move(soups[i]));
    in.push_back(std::move(s));
  }
  return from_solids(std::move(in), options, background);
}

void Model::finish(const ModelOptions& options) {
  names_[background_] = "background";
  std::vector<SolidPart*> parts;
  for (auto& s : solids_) {
    if (s.material == background_)
      throw ModelError("solid '" + s.name + "': material id " + std::to_string(s.material) +
                       " equals the background material");
    if (s.parts.empty()) throw ModelError("solid '" + s.name + "' has no parts");
    names_.emplace(s.material, s.name);
    for (auto& p : s.parts) {
      s.bbox.add(p.bbox());
      parts.push_back(&p);
      flat_parts_.emplace_back(&p, s.material);
    }
    box_.add(s.bbox);
  }
  // Parts are independent. A part with at least 1/threads of all triangles is built alone with
  // every thread on its BSP subtrees; the others one per worker, biggest first. The trees do not
  // depend on the thread count, so neither does the schedule's result.
  std::size_t total = 0;
  for (const SolidPart* p : parts) total += p->soup().size();
  std::vector<std::size_t> order(parts.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return parts[a]->soup().size() > parts[b]->soup().size(); });
  const unsigned threads = std::max(1u, options.threads);
  std::atomic<std::size_t> built{0};
  if (options.progress) options.progress("building trees of parts", 0, parts.size());
  auto build = [&](std::size_t i, unsigned bsp_threads) {
    BspOptions bo = options.bsp;
    bo.threads = bsp_threads;
    parts[i]->build(bo, options.build_surfaces);
    if (options.progress) options.progress("building trees of parts", ++built, parts.size());
  };
  std::size_t first_small = 0;
  while (first_small < order.size() && threads > 1 && parts[order[first_small]]->soup().size() * threads >= total)
    build(order[first_small++], threads);
  parallel_tasks(order.size() - first_small, threads, [&](std::size_t k) { build(order[first_small + k], 1); });
}

Classification Model::classify(Vec3 p) const {
  for (std::size_t i = 0; i < solids_.size(); ++i) {
    const Solid& s = solids_[i];
    if (!s.bbox.contains(p)) continue;
    Side side = Side::Outside;
    for (const SolidPart& part : s.parts) {
      if (!part.bbox().contains(p)) continue;
      Side ps = part.bsp().side(p);
      if (ps == Side::Inside) {
        side = ps;
        break;
      }
      if (ps == Side::OnBoundary) side = ps;
    }
    if (side != Side::Outside) return {s.material, static_cast<int>(i), side};
  }
  return {background_, -1, Side::Outside};
}

void Model::materials_in_box(const Box3& box, std::span<const Vec3> points, std::span<std::int32_t> out) const {
  auto disjoint = [&](const Box3& b) {
    return b.hi.x < box.lo.x || b.lo.x > box.hi.x || b.hi.y < box.lo.y || b.lo.y > box.hi.y ||
           b.hi.z < box.lo.z || b.lo.z > box.hi.z;
  };
  // Per part: -1 = ask per point, 0 = the whole box is outside, 1 = inside (no surface meets it).
  std::vector<std::int8_t> fixed;
  for (const Solid& s : solids_)
    for (const SolidPart& part : s.parts) {
      if (disjoint(part.bbox())) fixed.push_back(0);
      else if (part.surface().meets(box)) fixed.push_back(-1);
      else fixed.push_back(part.bsp().side(points.empty() ? box.lo : points[0]) == Side::Outside ? 0 : 1);
    }
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Vec3 p = points[k];
    std::int32_t m = background_;
    std::size_t i = 0;
    for (const Solid& s : solids_) {
      bool in = false;
      for (const SolidPart& part : s.parts) {
        std::int8_t f = fixed[i++];
        if (in) continue;
        in = f == 1 || (f < 0 && part.bbox().contains(p) && part.bsp().side(p) != Side::Outside);
      }
      if (in) {
        m = s.material;
        break;
      }
    }
    out[k] = m;
  }
}

bool Model::surface_within(int material, Vec3 p, double eps_squared) const {
  for (const Solid& s : solids_)
    if (material == background_ || s.material == material)
      for (const SolidPart& part : s.parts)
        if (box_distance2(part.bbox(), p) <= eps_squared * (1 + 1e-9) && part.surface().within(p, eps_squared))
          return true;
  return false;
}

bool Model::surface_meets(const Box3& box) const {
  auto disjoint = [&](const Box3& b) {
    return b.hi.x < box.lo.x || b.lo.x > box.hi.x || b.hi.y < box.lo.y || b.lo.y > box.hi.y ||
           b.hi.z < box.lo.z || b.lo.z > box.hi.z;
  };
  for (const Solid& s : solids_) {
    if (disjoint(s.bbox)) continue;
    for (const SolidPart& part : s.parts)
      if (!disjoint(part.bbox()) && part.surface().meets(box)) return true;
  }
  return false;
}

double Model::surface_distance(int material, Vec3 p) const {
  std::vector<std::optional<Vec3>> hints;
  return surface_distance(material, p, hints);
}

double Model::surface_distance(int material, Vec3 p, std::vector<std::optional<Vec3>>& hints) const {
  std::size_t nparts = 0;
  for (const Solid& s : solids_) nparts += s.parts.size();
  if (hints.size() != nparts) hints.assign(nparts, std::nullopt);
  double best2 = std::numeric_limits<double>::infinity();
  std::size_t i = 0;
  for (const Solid& s : solids_) {
    bool wanted = material == background_ || s.material == material;
    for (const SolidPart& part : s.parts) {
      std::size_t h = i++;
      if (!wanted || box_distance2(part.bbox(), p) >= best2) continue;  // cannot be nearer
      Vec3 c = hints[h] ? part.surface().closest_point(p, *hints[h]) : part.surface().closest_point(p);
      hints[h] = c;
      Vec3 d = c - p;
      best2 = std::min(best2, dot(d, d));
    }
  }
  return std::sqrt(best2);
}

Model::NearestSurfacePoint Model::nearest_surface_point(int material, Vec3 p, std::vector<std::optional<Vec3>>& hints,
                                                        std::uint32_t seed_part, const Vec3* seed) const {
  const auto& parts = flat_parts_;
  if (hints.size() != parts.size()) hints.assign(parts.size(), std::nullopt);
  NearestSurfacePoint best;
  double best2 = std::numeric_limits<double>::infinity();
  auto search = [&](std::size_t h, const Vec3* start) {
    const auto [part, part_material] = parts[h];
    if (!(material == background_ || part_material == material) || box_distance2(part->bbox(), p) >= best2)
      return;  // not its formation, or cannot be nearer
    const SurfaceIndex& surface = part->surface();
    Vec3 c = start ? surface.closest_point(p, *start) : hints[h] ? surface.closest_point(p, *hints[h]) : surface.closest_point(p);
    hints[h] = c;
    Vec3 d = c - p;
    if (dot(d, d) < best2) {
      best2 = dot(d, d);
      best.point = c;
      best.part = static_cast<std::uint32_t>(h);
    }
  };
  if (seed && seed_part < parts.size()) search(seed_part, seed);
  for (std::size_t h = 0; h < parts.size(); ++h)
    if (!(seed && h == seed_part)) search(h, nullptr);
  best.distance = std::sqrt(best2);
  return best;
}

std::map<int, double> Model::material_volumes() const {
  std::map<int, double> v;
  for (const Solid& s : solids_) v[s.material] += s.volume;
  return v;
}

}  // namespace hulk
