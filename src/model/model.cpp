#include "hulk/model/model.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <limits>

#include "hulk/common/error.hpp"
#include "hulk/common/parallel.hpp"
#include "hulk/soup/volume.hpp"

namespace hulk {

SolidPart::SolidPart(TriangleSoup soup, std::vector<soup::EdgeUse> edge_uses)
    : soup_(std::make_shared<const TriangleSoup>(std::move(soup))), bbox_(soup_->bbox()), edge_uses_(std::move(edge_uses)) {}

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
  using Clock = std::chrono::steady_clock;
  if (!bsp_) {
    const auto t = Clock::now();
    BspOptions o = options;
    if (!edge_uses_.empty()) o.edge_uses = &edge_uses_;
    bsp_ = std::make_unique<BspTree>(BspTree::build(soup(), o));
    std::vector<soup::EdgeUse>().swap(edge_uses_);
    bsp_seconds_ = std::chrono::duration<double>(Clock::now() - t).count();
  }
  if (surface) build_surface();
}

void SolidPart::build_surface() {
  if (surface_) return;
  const auto t = std::chrono::steady_clock::now();
  surface_ = std::make_unique<SurfaceIndex>(soup_);
  surface_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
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
  for (std::size_t si = 0; si < solids_.size(); ++si) {
    Solid& s = solids_[si];
    if (s.material == background_)
      throw ModelError("solid '" + s.name + "': material id " + std::to_string(s.material) +
                       " equals the background material");
    if (s.parts.empty()) throw ModelError("solid '" + s.name + "' has no parts");
    names_.emplace(s.material, s.name);
    for (auto& p : s.parts) {
      s.bbox.add(p.bbox());
      parts.push_back(&p);
      flat_parts_.push_back({&p, s.material, static_cast<std::uint32_t>(si)});
    }
    box_.add(s.bbox);
  }
  {
    std::vector<Box3> boxes;
    std::vector<std::uint32_t> ids;
    std::map<int, std::pair<std::vector<Box3>, std::vector<std::uint32_t>>> by_material;
    for (std::uint32_t id = 0; id < flat_parts_.size(); ++id) {
      const Box3& b = flat_parts_[id].part->bbox();
      boxes.push_back(b);
      ids.push_back(id);
      auto& [mb, mi] = by_material[flat_parts_[id].material];
      mb.push_back(b);
      mi.push_back(id);
    }
    all_parts_ = PartIndex(boxes, ids);
    for (auto& [m, bi] : by_material) parts_of_material_.emplace(m, PartIndex(bi.first, bi.second));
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
  for (auto& s : solids_) {
    s.times.bsp = s.times.surface = 0;
    for (const auto& p : s.parts) {
      s.times.bsp += p.bsp_seconds();
      s.times.surface += p.surface_seconds();
    }
  }
}

namespace {

// Candidate part ids of one query (thread-local: the queries run on every worker).
std::vector<std::uint32_t>& scratch_ids() {
  thread_local std::vector<std::uint32_t> ids;
  ids.clear();
  return ids;
}

const PartIndex kNoParts;

}  // namespace

const PartIndex& Model::index_for(int material) const {
  if (material == background_) return all_parts_;
  auto it = parts_of_material_.find(material);
  return it == parts_of_material_.end() ? kNoParts : it->second;
}

// The parts whose boxes contain p, in solid order; the first solid with a part not Outside wins,
// exactly as trying every solid in order would (a part whose box misses p is Outside).
Classification Model::classify(Vec3 p) const {
  std::vector<std::uint32_t>& cand = scratch_ids();
  all_parts_.containing(p, [&](std::uint32_t id) { cand.push_back(id); });
  std::sort(cand.begin(), cand.end());
  for (std::size_t k = 0; k < cand.size();) {
    const std::uint32_t s = flat_parts_[cand[k]].solid;
    Side side = Side::Outside;
    for (; k < cand.size() && flat_parts_[cand[k]].solid == s; ++k) {
      if (side == Side::Inside) continue;
      const Side ps = flat_parts_[cand[k]].part->bsp().side(p);
      if (ps != Side::Outside) side = ps;
    }
    if (side != Side::Outside) return {solids_[s].material, static_cast<int>(s), side};
  }
  return {background_, -1, Side::Outside};
}

void Model::materials_in_box(const Box3& box, std::span<const Vec3> points, std::span<std::int32_t> out) const {
  // The parts whose boxes meet the box, in solid order; the others are outside at every point.
  std::vector<std::uint32_t> cand;
  parts_meeting(box, cand);
  // Per candidate: -1 = ask per point, 0 = the whole box is outside, 1 = inside (no surface meets it).
  std::vector<std::int8_t> fixed;
  fixed.reserve(cand.size());
  for (std::uint32_t id : cand) {
    const SolidPart& part = *flat_parts_[id].part;
    if (part.surface().meets(box)) fixed.push_back(-1);
    else fixed.push_back(part.bsp().side(points.empty() ? box.lo : points[0]) == Side::Outside ? 0 : 1);
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Vec3 p = points[k];
    std::int32_t m = background_;
    for (std::size_t i = 0; i < cand.size();) {
      const std::uint32_t s = flat_parts_[cand[i]].solid;
      bool in = false;
      for (; i < cand.size() && flat_parts_[cand[i]].solid == s; ++i) {
        if (in) continue;
        const std::int8_t f = fixed[i];
        const SolidPart& part = *flat_parts_[cand[i]].part;
        in = f == 1 || (f < 0 && part.bbox().contains(p) && part.bsp().side(p) != Side::Outside);
      }
      if (in) {
        m = solids_[s].material;
        break;
      }
    }
    out[k] = m;
  }
}

bool Model::surface_within(int material, Vec3 p, double eps_squared) const {
  // Parts whose box is within the reach (with a margin far above the box distance's rounding,
  // so every decision is still the exact predicate's); a bound of -inf stops the search.
  double bound2 = std::nextafter(eps_squared * (1 + 1e-9), std::numeric_limits<double>::infinity());
  bool found = false;
  index_for(material).nearest(p, bound2, [&](std::uint32_t id) {
    if (flat_parts_[id].part->surface().within(p, eps_squared)) {
      found = true;
      bound2 = -std::numeric_limits<double>::infinity();
    }
  });
  return found;
}

void Model::parts_meeting(const Box3& box, std::vector<std::uint32_t>& ids) const {
  ids.clear();
  all_parts_.meeting(box, [&](std::uint32_t id) {
    ids.push_back(id);
    return false;
  });
  std::sort(ids.begin(), ids.end());
}

bool Model::surface_meets(const Box3& box) const {
  return all_parts_.meeting(box, [&](std::uint32_t id) { return flat_parts_[id].part->surface().meets(box); });
}

double Model::surface_distance(int material, Vec3 p) const {
  return nearest_surface_point(material, p, std::numeric_limits<double>::infinity(), 0, nullptr).distance;
}

double Model::surface_distance(int material, Vec3 p, std::vector<std::optional<Vec3>>&) const {
  return surface_distance(material, p);
}

Model::NearestSurfacePoint Model::nearest_surface_point(int material, Vec3 p, std::vector<std::optional<Vec3>>&,
                                                        std::uint32_t seed_part, const Vec3* seed) const {
  return nearest_surface_point(material, p, std::numeric_limits<double>::infinity(), seed_part, seed);
}

Model::NearestSurfacePoint Model::nearest_surface_point(int material, Vec3 p, double bound2, std::uint32_t seed_part,
                                                        const Vec3* seed) const {
  NearestSurfacePoint best;
  best.distance = std::numeric_limits<double>::infinity();
  double best2 = bound2;
  bool have = false;
  // The seed is a point of its part: it bounds the search from the start.
  const bool seeded = seed && seed_part < flat_parts_.size() &&
                      (material == background_ || flat_parts_[seed_part].material == material);
  if (seeded) {
    const Vec3 d = *seed - p;
    if (dot(d, d) < best2) {
      best2 = dot(d, d);
      best.point = *seed;
      best.part = seed_part;
      have = true;
    }
  }
  index_for(material).nearest(p, best2, [&](std::uint32_t id) {
    if (flat_parts_[id].part->surface().nearest_within(p, best2, best.point)) {
      best.part = id;
      have = true;
    }
  });
  if (have) best.distance = std::sqrt(best2);
  return best;
}

std::map<int, double> Model::material_volumes() const {
  std::map<int, double> v;
  for (const Solid& s : solids_) v[s.material] += s.volume;
  return v;
}

}  // namespace hulk
