// Internal to the bsp module: fragments of input triangles with implicit vertices, and their
// exact classification and cutting by splitting planes.
#pragma once
#include <cstdint>
#include <vector>

#include "bsp_internal.hpp"

namespace hulk::bspi {

struct SplitMix {
  std::uint64_t s;
  explicit SplitMix(std::uint64_t seed) : s(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }
};

struct Partition {
  std::uint32_t front = 0, back = 0, coplanar = 0;
};

// A vertex made by a cut, defined by input data only (never by another made vertex):
// kind 0: edge k of triangle t (corner k to k+1) meets plane h;
// kind 1: the plane of triangle t meets planes r and h.
// Plane ids: a triangle index, or (number of triangles + free plane index).
struct SplitVertex {
  std::uint32_t t, r, h;
  std::uint8_t kind, k;
};

// Fragment buffers are flat: [t, n, v0, e0, v1, e1, ...], vertex ids (input point index, or
// points.size() + split vertex index) and, for each edge v_i -> v_{i+1}, its support: an input
// edge of t (kEdgeBit | k) or a plane id.
class FragmentStore {
 public:
  static constexpr std::uint32_t kEdgeBit = 0x80000000u;
  static constexpr std::uint32_t kNoNbr = 0xFFFFFFFFu;

  // `free_planes`: the splitting planes that are not triangle planes, in plane-id order (this
  // store appends to it).
  FragmentStore(const BspTree::Impl& d, std::vector<FreePlane>& free_planes) : D(d), free_(&free_planes) {}
  // Plane classes, edge neighbours, memo arrays. `uses`: the soup's edge uses when verified
  // (BspOptions::edge_uses), their triangle t being D.tris[placed[t]]; else sorted here.
  void prepare(const std::vector<soup::EdgeUse>* uses, const std::vector<std::uint32_t>& placed);
  // A store for building subtrees on another thread: it shares the plane classes (read-only),
  // starts from this store's vertices and appends its own to `free_planes` (which starts as a
  // copy of this store's). rewind() drops what a subtree added, so one fork serves many subtrees.
  FragmentStore fork(std::vector<FreePlane>& free_planes) const;
  void rewind();
  std::size_t own_split_vertices() const { return sv_.size() - base_sv_; }
  void push_triangle(std::vector<std::uint32_t>& buf, std::uint32_t t) const;
  void offsets(const std::vector<std::uint32_t>& buf, std::vector<std::uint32_t>& out) const;
  // For the fragments at offsets `offs` of buf: their approximate boxes (heuristics only), and
  // the input points among their vertices, in one pass of scattered reads.
  void sample(const std::vector<std::uint32_t>& buf, const std::vector<std::uint32_t>& offs, std::vector<Box3>& boxes,
              std::vector<Vec3>& input_points) const;
  // Approximate cost of splitting by triangle t: cuts and imbalance. gather() first copies the
  // node's approximate vertex positions into one contiguous run, so that k candidates cost k
  // cache-friendly passes.
  void gather(const std::vector<std::uint32_t>& buf, const std::vector<std::uint32_t>& offs);
  // Stops early, returning a value >= bound, once t cannot score below `bound`.
  double score(std::uint32_t t, double bound) const;

  // Exact partitions. Fragments of t's plane class, and any other fragment exactly in the plane,
  // are absorbed. partition_free appends a free plane to D.free_planes; undo_free removes it and
  // the vertices its cuts made.
  Partition partition(const std::vector<std::uint32_t>& buf, std::uint32_t t,
                      std::vector<std::uint32_t>& front, std::vector<std::uint32_t>& back);
  Partition partition_free(const std::vector<std::uint32_t>& buf, int axis, double value,
                           std::vector<std::uint32_t>& front, std::vector<std::uint32_t>& back);
  void undo_free();

  std::size_t split_vertex_count() const { return sv_.size(); }
  std::size_t bytes() const;
  PredicateCount point_count, edge_count, three_count;
  std::size_t splits = 0;         // fragments cut in two
  std::size_t prepare_bytes = 0;  // high-water mark of prepare()
  std::uint32_t plane_classes() const { return nC_; }

 private:
  const BspTree::Impl& D;
  std::vector<FreePlane>* free_;
  std::uint32_t nT_ = 0, nP_ = 0, nC_ = 0;
  std::vector<std::uint32_t> cls_own_, nbr_own_;  // filled by prepare(); forks share them
  const std::uint32_t* cls_ = nullptr;  // plane class per triangle
  const std::uint32_t* nbr_ = nullptr;  // 3 per triangle: class of the neighbour across edge k
  std::size_t base_sv_ = 0, base_free_ = 0;  // what a fork started from
  std::vector<SplitVertex> sv_;
  std::vector<Vec3> approx_;        // approximate position of split vertices (heuristics only)
  std::vector<std::uint32_t> stamp_;
  std::vector<std::int8_t> memo_;
  std::vector<std::int8_t> sg_;
  std::vector<Vec3> gpos_;
  std::vector<std::uint32_t> gstart_, gcls_;
  double gsize_ = 0;
  std::uint32_t cur_ = 0;
  // The current splitting plane (and, for a triangle plane, its point filter).
  PlaneD H_;
#ifndef HULK_INEXACT
  PointSideFilter hf_;
#endif
  std::uint32_t hid_ = 0, hcls_ = 0;
  std::size_t undo_sv_ = 0, undo_splits_ = 0;

  PlaneD plane(std::uint32_t id) const {
    return id < nT_ ? plane_of_triangle(D.points, D.tris[id], D.shape[id])
                    : plane_of_free((*free_)[id - nT_]);
  }
  std::uint32_t class_of(std::uint32_t id) const { return id < nT_ ? cls_[id] : nC_ + (id - nT_); }
  Vec3 pos(std::uint32_t v) const { return v < nP_ ? D.points[v] : approx_[v - nP_]; }
  void set_plane(std::uint32_t id);
  int point_side(Vec3 p);  // an input point against the current plane
  int vside(std::uint32_t v);
  int classify(const std::uint32_t* f);
  std::uint32_t new_vertex(std::uint32_t t, std::uint32_t support);
  void cut(const std::uint32_t* f, std::vector<std::uint32_t>& front, std::vector<std::uint32_t>& back);
  Partition run(const std::vector<std::uint32_t>& buf, bool absorb_class,
                std::vector<std::uint32_t>& front, std::vector<std::uint32_t>& back);
};

}  // namespace hulk::bspi
