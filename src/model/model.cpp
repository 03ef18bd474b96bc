#include "hulk/model/model.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "hulk/common/error.hpp"
#include "hulk/generate/generate.hpp"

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

double soup_volume(const TriangleSoup& soup) {
  Box3 b = soup.bbox();
  Vec3 c = 0.5 * (b.lo + b.hi);
  // Neumaier summation of signed tetrahedron volumes against the box centre.
  double sum = 0, comp = 0;
  for (const Tri& t : soup.triangles) {
    Vec3 a = soup.points[t[0]] - c, p = soup.points[t[1]] - c, q = soup.points[t[2]] - c;
    double v = dot(a, cross(p, q)) / 6.0;
    double s = sum + v;
    comp += std::abs(sum) >= std::abs(v) ? (sum - s) + v : (v - s) + sum;
    sum = s;
  }
  return sum + comp;
}

std::size_t Solid::triangles() const {
  std::size_t n = 0;
  for (const auto& p : parts) n += p.soup.size();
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
      SolidPart part;
      part.soup = std::move(soup);
      solid.volume += soup_volume(part.soup);
      solid.parts.push_back(std::move(part));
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
      p.bbox = p.soup.bbox();
      s.bbox.add(p.bbox);
      parts.push_back(&p);
    }
    box_.add(s.bbox);
  }
  // Parts are independent: build their trees in parallel, one part per worker.
  std::vector<std::exception_ptr> errors(parts.size());
  std::atomic<std::size_t> built{0};
  if (options.progress) options.progress("building trees of parts", 0, parts.size());
  auto build = [&](std::size_t i) {
    try {
      parts[i]->bsp = std::make_unique<BspTree>(BspTree::build(parts[i]->soup, options.bsp));
      if (options.build_surfaces) parts[i]->surface = std::make_unique<SurfaceIndex>(parts[i]->soup);
    } catch (...) {
      errors[i] = std::current_exception();
    }
    if (options.progress) options.progress("building trees of parts", ++built, parts.size());
  };
  unsigned workers = std::max(1u, std::min<unsigned>(options.threads, parts.size()));
  std::vector<std::thread> pool;
  std::atomic<std::size_t> next{0};
  for (unsigned w = 0; w < workers; ++w)
    pool.emplace_back([&] {
      for (std::size_t i; (i = next++) < parts.size();) build(i);
    });
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

Classification Model::classify(Vec3 p) const {
  for (std::size_t i = 0; i < solids_.size(); ++i) {
    const Solid& s = solids_[i];
    if (!s.bbox.contains(p)) continue;
    Side side = Side::Outside;
    for (const SolidPart& part : s.parts) {
      if (!part.bbox.contains(p)) continue;
      Side ps = part.bsp->side(p);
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

bool Model::surface_within(int material, Vec3 p, double eps_squared) const {
  for (const Solid& s : solids_)
    if (material == background_ || s.material == material)
      for (const SolidPart& part : s.parts)
        if (box_distance2(part.bbox, p) <= eps_squared * (1 + 1e-9) && part.surface->within(p, eps_squared))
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
      if (!disjoint(part.bbox) && part.surface->meets(box)) return true;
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
      if (!wanted || box_distance2(part.bbox, p) >= best2) continue;  // cannot be nearer
      Vec3 c = hints[h] ? part.surface->closest_point(p, *hints[h]) : part.surface->closest_point(p);
      hints[h] = c;
      Vec3 d = c - p;
      best2 = std::min(best2, dot(d, d));
    }
  }
  return std::sqrt(best2);
}

Model model_of(const GeneratedModel& g, const ModelOptions& options) {
  std::vector<SolidInput> solids;
  for (const auto& s : g.solids) {
    SolidInput in{s.name, s.material, {}};
    for (const auto& p : s.parts) in.parts.push_back(p.soup);
    solids.push_back(std::move(in));
  }
  Model m = Model::from_solids(std::move(solids), options, g.background_material);
  m.set_box(g.box);
  return m;
}

std::map<int, double> Model::material_volumes() const {
  std::map<int, double> v;
  for (const Solid& s : solids_) v[s.material] += s.volume;
  return v;
}

}  // namespace hulk
