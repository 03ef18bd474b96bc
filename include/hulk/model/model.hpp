// The model: solids in priority order with material ids and names, the domain box, and the
// material lookup (first containing solid wins; solids are closed sets).
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hulk/bsp/bsp.hpp"
#include "hulk/common/progress_hook.hpp"
#include "hulk/distance/distance.hpp"
#include "hulk/common/geometry.hpp"
#include "hulk/repair/repair.hpp"
#include "hulk/model/part_index.hpp"
#include "hulk/model/solid_spec.hpp"
#include "hulk/soup/soup.hpp"

namespace hulk {

// One closed surface of a solid (one file): its own BSP tree, because the parts of one formation
// may touch (blocks across a fault whose throw is less than the layer thickness), and a BSP over
// touching shells would take IN/OUT from faces that are interior to the union.
// The soup is shared and immutable, so the trees built on it may keep it however the part moves.
// Accessors throw std::logic_error for what was not built.
class SolidPart {
 public:
  SolidPart() = default;
  // `edge_uses`: the soup's, if the check sorted them (CheckOptions::edge_uses); the BSP build
  // takes them when they match, and drops them.
  explicit SolidPart(TriangleSoup soup, std::vector<soup::EdgeUse> edge_uses = {});
  const TriangleSoup& soup() const;
  const Box3& bbox() const { return bbox_; }
  const BspTree& bsp() const;
  const SurfaceIndex& surface() const;  // only when built with surfaces
  bool has_surface() const { return surface_ != nullptr; }
  // Wall-clock seconds the builds took (0 for what was not built).
  double bsp_seconds() const { return bsp_seconds_; }
  double surface_seconds() const { return surface_seconds_; }
  // Builds the BSP tree and, when `surface`, the AABB tree (each at most once).
  void build(const BspOptions& options, bool surface);
  void build_surface();  // the AABB tree alone (at most once)

 private:
  std::shared_ptr<const TriangleSoup> soup_;
  Box3 bbox_;
  std::unique_ptr<BspTree> bsp_;
  std::unique_ptr<SurfaceIndex> surface_;
  std::vector<soup::EdgeUse> edge_uses_;  // until the BSP build
  double bsp_seconds_ = 0, surface_seconds_ = 0;
};

// What each pre-pass step of one solid cost, wall-clock seconds of the thread(s) doing it
// (solids run in parallel, so sums over solids exceed the elapsed time).
struct PrepassTimes {
  double read = 0;     // reading and welding its files
  double repair = 0;   // repair steps 1-4 (0 without repair)
  double check = 0;    // the check after repair, or the validation without repair
  double bsp = 0;      // BSP trees of its parts
  double surface = 0;  // AABB trees of its parts
  double total() const { return read + repair + check + bsp + surface; }
  PrepassTimes& operator+=(const PrepassTimes& o) {
    read += o.read;
    repair += o.repair;
    check += o.check;
    bsp += o.bsp;
    surface += o.surface;
    return *this;
  }
};

struct Solid {
  std::string name;
  int material = 0;
  std::vector<SolidPart> parts;
  Box3 bbox;
  double volume = 0;  // stated by the manifest, else the divergence-theorem volume of the parts
  std::size_t triangles() const;
  std::optional<RepairReport> repair;  // what the pre-pass changed (when it ran)
  PrepassTimes times;                  // read, repair and check (Model::load), trees (every model)
  // Passed the pre-pass check (Model::load): every part closed, 2-manifold, outward oriented,
  // so later passes need not check it again. False for solids given in memory.
  bool validated = false;
};

// A solid given in memory: its parts (closed surfaces) and material.
struct SolidInput {
  std::string name;
  int material = -1;  // -1: position 1..n
  std::vector<TriangleSoup> parts;
};

struct Classification {
  int material = 0;    // background material when no solid contains the point
  int solid = -1;      // index of the winning solid, -1 for none
  Side where = Side::Outside;  // Inside or OnBoundary of the winning solid
};

struct ModelOptions {
  BspOptions bsp;
  bool build_surfaces = true;  // AABB trees (mesher needs them, classify does not)
  unsigned threads = 1;        // solids are built in parallel
  // The repair pre-pass before building: on by default. Off, the solids are still
  // validated (closed, 2-manifold, consistently outward oriented) and refused otherwise, since
  // a BSP tree of an open surface answers nonsense.
  bool repair = true;
  RepairOptions repair_options;
  ProgressHook progress;  // solids read and repaired, then trees built (done of total)
};

class Model {
 public:
  // Reads every solid's files (one part per file), builds the BSP (and AABB) trees. Parts must
  // be closed.
  static Model load(const ModelSpec& spec, const ModelOptions& options = {});
  // Takes solids already in memory (tests, repair pass).
  static Model from_solids(std::vector<SolidInput> solids, const ModelOptions& options = {}, int background = 0);
  // One part per solid, materials by position unless given.
  static Model from_soups(std::vector<TriangleSoup> soups, std::vector<int> materials = {},
                          const ModelOptions& options = {}, int background = 0);

  Classification classify(Vec3 p) const;
  int material_at(Vec3 p) const { return classify(p).material; }
  // material_at for points that all lie in the closed box `box`: a part whose surface misses the
  // box has one answer for the whole box, so only the parts the box meets are queried per point.
  void materials_in_box(const Box3& box, std::span<const Vec3> points, std::span<std::int32_t> out) const;

  // Exact: some triangle of a solid with this material (any solid for the background) lies
  // within sqrt(eps_squared) of p.
  bool surface_within(int material, Vec3 p, double eps_squared) const;
  // Exact: some triangle of any solid meets the closed box.
  bool surface_meets(const Box3& box) const;
  // Distance from p to the surface of the solids of `material` (of every solid for the
  // background), the nearest triangle found by a bounded search in doubles: exact up to the
  // rounding of the point-triangle distance. For solids that do not overlap this is the distance
  // to the nearest surface of any solid, since a nearer one would have to cut into the cell's
  // own solid. Infinite when the model has no part of that material.
  double surface_distance(int material, Vec3 p) const;
  // The same (the hints are no longer needed: kept for callers).
  double surface_distance(int material, Vec3 p, std::vector<std::optional<Vec3>>& hints) const;
  // The nearest point itself, and its part (index in solid/part order). `seed`, a point on part
  // seed_part near the answer (e.g. the previous cycle's answer for the parent cell), bounds the
  // search from the start. The seed only speeds the search up; the answer is the nearest point
  // either way (up to rounding; of equally near points, the one found first).
  struct NearestSurfacePoint {
    double distance = 0;
    Vec3 point;
    std::uint32_t part = 0;
  };
  NearestSurfacePoint nearest_surface_point(int material, Vec3 p, std::vector<std::optional<Vec3>>& hints,
                                            std::uint32_t seed_part, const Vec3* seed) const;
  // Only points closer than sqrt(bound2): distance infinite (and part, point unset) when the
  // surface is not that near; otherwise the same nearest point as without the bound.
  NearestSurfacePoint nearest_surface_point(int material, Vec3 p, double bound2, std::uint32_t seed_part,
                                            const Vec3* seed) const;

  // The ids (positions in solid/part order) of the parts whose bounding box meets the closed
  // box, ascending, into `ids` (cleared first): the only parts that can answer differently at
  // different points of the box.
  void parts_meeting(const Box3& box, std::vector<std::uint32_t>& ids) const;

  const std::vector<Solid>& solids() const { return solids_; }
  const Box3& box() const { return box_; }
  void set_box(const Box3& b) { box_ = b; }
  int background() const { return background_; }
  // Material ids in ascending order with their names (first solid of that id; "background").
  const std::map<int, std::string>& material_names() const { return names_; }
  // Exact volume per material (sum over its solids).
  std::map<int, double> material_volumes() const;

 private:
  void finish(const ModelOptions& options);
  std::vector<Solid> solids_;
  Box3 box_;
  int background_ = 0;
  std::map<int, std::string> names_;
  struct FlatPart {
    const SolidPart* part;
    int material;
    std::uint32_t solid;
  };
  std::vector<FlatPart> flat_parts_;  // every part in solid order (its index: the part's id)
  // Bounding-box trees over the parts (ids into flat_parts_): all of them, and per material.
  PartIndex all_parts_;
  std::map<int, PartIndex> parts_of_material_;
  const PartIndex& index_for(int material) const;  // every part for the background
};

// Divergence-theorem volume of a closed, oriented soup (compensated summation, centred).
double soup_volume(const TriangleSoup& soup);
// Surface area of a soup (sum of triangle areas).
double soup_area(const TriangleSoup& soup);

}  // namespace hulk
