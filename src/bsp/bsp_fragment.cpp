// Fragments with implicit vertices: exact classification against a splitting plane and cutting.
// A kernel translation unit: compiled with HULK_INEXACT (hulk-fast), made vertices are rounded
// points classified by the plain-double predicate.
#include "bsp_fragment.hpp"

#include "common/disjoint_sets.hpp"
#include "hulk/soup/topology.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace hulk::bspi {

void FragmentStore::prepare(const std::vector<soup::EdgeUse>* uses, const std::vector<std::uint32_t>& placed) {
  nT_ = static_cast<std::uint32_t>(D.tris.size());
  nP_ = static_cast<std::uint32_t>(D.points.size());
  // Plane classes: union edge-adjacent triangles that are exactly coplanar.
  DisjointSets uf(nT_);
  {
    // Edge uses in (edge, triangle, corner) order (the triangles are non-degenerate). Uses handed
    // over number the soup's triangles and points: only their grouping by edge and (t, c) are
    // read, and a manifold edge's two uses give the same neighbours and classes in any order.
    std::vector<soup::EdgeUse> own;
    if (!uses) own = soup::edge_uses(D.tris);
    const std::vector<soup::EdgeUse>& e = uses ? *uses : own;
    auto tri = [&](std::uint32_t t) { return uses ? placed[t] : t; };
    prepare_bytes = e.capacity() * sizeof(e[0]) + uf.p.capacity() * 4 + 3 * 4 * static_cast<std::size_t>(nT_) +
                    2 * 4 * static_cast<std::size_t>(nT_);  // edges, union-find, neighbours, class ids
    nbr_own_.assign(3 * static_cast<std::size_t>(nT_), kNoNbr);
    soup::for_each_edge(e, [&](std::size_t i, std::size_t j) {
      for (std::size_t x = i; x < j; ++x)
        for (std::size_t y = x + 1; y < j; ++y) {
          const std::uint32_t tx = tri(e[x].t), ty = tri(e[y].t);
          const std::size_t ux = 3 * std::size_t(tx) + e[x].c, uy = 3 * std::size_t(ty) + e[y].c;
          if (nbr_own_[ux] == kNoNbr) nbr_own_[ux] = ty;
          if (nbr_own_[uy] == kNoNbr) nbr_own_[uy] = tx;
          std::int8_t sx = D.shape[tx], sy = D.shape[ty];
          bool coplanar;
          if (sx >= 0 || sy >= 0) {
            // Axis-aligned planes sharing an edge coincide iff they have the same axis.
            coplanar = sx >= 0 && sy >= 0 && (sx & 3) == (sy & 3);
          } else {
            const Tri& a = D.tris[tx];
            const Tri& b = D.tris[ty];
            const int k = (e[y].c + 2) % 3;  // corner of ty opposite the shared edge
            ++point_count.calls;
            coplanar = orient3d(D.points[a[0]], D.points[a[1]], D.points[a[2]], D.points[b[k]],
                                point_count.fallbacks) == 0;
          }
          if (coplanar) uf.unite(tx, ty);
        }
    });
  }
  cls_own_.assign(nT_, 0);
  std::vector<std::uint32_t>& cls = cls_own_;
  std::vector<std::uint32_t>& nbr = nbr_own_;
  std::vector<std::uint32_t> id(nT_, kNoNbr);
  nC_ = 0;
  for (std::uint32_t t = 0; t < nT_; ++t) {
    std::uint32_t r = uf.find(t);
    if (id[r] == kNoNbr) id[r] = nC_++;
    cls[t] = id[r];
  }
  for (std::uint32_t t = 0; t < nT_; ++t)
    for (int k = 0; k < 3; ++k) {
      std::uint32_t& n = nbr[3 * t + k];
      n = n == kNoNbr ? cls[t] : cls[n];
    }
  cls_ = cls_own_.data();
  nbr_ = nbr_own_.data();
  // Cuts make about 1-4 vertices per triangle: reserving (address space only until used) spares
  // the copies, and the page faults on fresh memory, of repeated growth.
  const std::size_t expect = 3 * static_cast<std::size_t>(nT_);
  sv_.reserve(expect);
  approx_.reserve(expect);
  stamp_.reserve(nP_ + expect);
  memo_.reserve(nP_ + expect);
  stamp_.assign(nP_, 0);
  memo_.assign(nP_, 0);
}

FragmentStore FragmentStore::fork(std::vector<FreePlane>& free_planes) const {
  FragmentStore f(D, free_planes);
  free_planes = *free_;
  f.nT_ = nT_;
  f.nP_ = nP_;
  f.nC_ = nC_;
  f.cls_ = cls_;
  f.nbr_ = nbr_;
  f.sv_ = sv_;
  f.approx_ = approx_;
  f.stamp_.assign(stamp_.size(), 0);  // cur_ = 0: no memo is valid
  f.memo_.assign(memo_.size(), 0);
  f.base_sv_ = sv_.size();
  f.base_free_ = free_planes.size();
  return f;
}

void FragmentStore::rewind() {
  sv_.resize(base_sv_);
  approx_.resize(base_sv_);
  stamp_.resize(nP_ + base_sv_);
  memo_.resize(nP_ + base_sv_);
  free_->resize(base_free_);
}

void FragmentStore::push_triangle(std::vector<std::uint32_t>& buf, std::uint32_t t) const {
  const Tri& tr = D.tris[t];
  buf.insert(buf.end(), {t, 3u, tr[0], kEdgeBit | 0u, tr[1], kEdgeBit | 1u, tr[2], kEdgeBit | 2u});
}

void FragmentStore::offsets(const std::vector<std::uint32_t>& buf, std::vector<std::uint32_t>& out) const {
  out.clear();
  for (std::size_t p = 0; p < buf.size(); p += 2 + 2 * buf[p + 1]) out.push_back(static_cast<std::uint32_t>(p));
}

void FragmentStore::sample(const std::vector<std::uint32_t>& buf, const std::vector<std::uint32_t>& offs,
                           std::vector<Box3>& boxes, std::vector<Vec3>& input_points) const {
  boxes.resize(offs.size());
  input_points.clear();
  for (std::size_t k = 0; k < offs.size(); ++k) {
    const std::uint32_t* f = &buf[offs[k]];
    Box3 b;
    for (std::uint32_t i = 0; i < f[1]; ++i) {
      const std::uint32_t v = f[2 + 2 * i];
      const Vec3 p = pos(v);
      b.add(p);
      if (v < nP_) input_points.push_back(p);
    }
    boxes[k] = b;
  }
}

void FragmentStore::gather(const std::vector<std::uint32_t>& buf, const std::vector<std::uint32_t>& offs) {
  gpos_.clear();
  gstart_.clear();
  gcls_.clear();
  for (std::uint32_t o : offs) {
    gstart_.push_back(static_cast<std::uint32_t>(gpos_.size()));
    gcls_.push_back(cls_[buf[o]]);
    for (std::uint32_t i = 0; i < buf[o + 1]; ++i) gpos_.push_back(pos(buf[o + 2 + 2 * i]));
  }
  gstart_.push_back(static_cast<std::uint32_t>(gpos_.size()));
  Box3 b;
  for (const Vec3& p : gpos_) b.add(p);
  gsize_ = b.max_extent() + std::fabs(b.lo.x) + std::fabs(b.lo.y) + std::fabs(b.lo.z);
}

double FragmentStore::score(std::uint32_t t, double bound) const {
  const Tri& tr = D.tris[t];
  Vec3 a = D.points[tr[0]];
  Vec3 n = cross(D.points[tr[1]] - a, D.points[tr[2]] - a);
  // Heuristic only: a tolerance relative to the node's size keeps touching fragments uncut.
  double tol = 1e-12 * (std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z)) * gsize_;
  double d = dot(n, a);
  std::uint32_t c = cls_[t];
  int front = 0, back = 0, cuts = 0;
  const std::size_t m = gstart_.size() - 1;
  for (std::size_t f = 0; f < m; ++f) {
    // The rest can at best even out the imbalance: a lower bound of the final score.
    if ((f & 15) == 0) {
      double rest = static_cast<double>(m - f);
      if (3.0 * cuts + std::max(0.0, std::abs(front - back) - rest) >= bound) return bound;
    }
    if (gcls_[f] == c) continue;
    bool pos_ = false, neg = false;
    for (std::uint32_t i = gstart_[f]; i < gstart_[f + 1]; ++i) {
      double s = dot(n, gpos_[i]) - d;
      pos_ |= s > tol;
      neg |= s < -tol;
    }
    if (pos_ && neg)
      ++cuts;
    else if (pos_)
      ++front;
    else
      ++back;
  }
  return 3.0 * cuts + std::abs(front - back);
}

void FragmentStore::set_plane(std::uint32_t id) {
  H_ = plane(id);
#ifndef HULK_INEXACT
  if (H_.axis < 0) hf_ = PointSideFilter(H_.a, H_.b, H_.c);
#endif
  hid_ = id;
  hcls_ = class_of(id);
  if (++cur_ == 0) {  // stamp wrap-around: forget every memo
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    cur_ = 1;
  }
}

int FragmentStore::point_side(Vec3 p) {
  ++point_count.calls;
#ifndef HULK_INEXACT
  if (H_.axis < 0) return hf_.side(p, point_count.fallbacks);
#endif
  return side_of_point(H_, p, point_count.fallbacks);
}

int FragmentStore::vside(std::uint32_t v) {
  // An input point against an axis-aligned plane is one comparison: cheaper than the memo.
  if (v < nP_ && H_.axis >= 0) {
    ++point_count.calls;
    return side_of_axis_point(H_, D.points[v]);
  }
  if (stamp_[v] == cur_) return memo_[v];
  int s;
  if (v < nP_) {
    s = point_side(D.points[v]);
  } else if (!kExactKernel) {
    s = point_side(approx_[v - nP_]);  // the rounded vertex, as is
  } else {
    const SplitVertex x = sv_[v - nP_];
    if (x.kind == 0) {
      // On the input edge, strictly between its ends: the ends decide unless they disagree.
      std::uint32_t a = D.tris[x.t][x.k], b = D.tris[x.t][(x.k + 1) % 3];
      if (hcls_ == cls_[x.t] || hcls_ == nbr_[3 * x.t + x.k] || hcls_ == class_of(x.h)) {
        s = 0;
      } else {
        int sa = vside(a), sb = vside(b);
        if (sa == sb || sb == 0)
          s = sa;
        else if (sa == 0)
          s = sb;
        else {
          ++edge_count.calls;
          s = side_of_edge_point(D.points[a], D.points[b], plane(x.h), H_, edge_count.fallbacks);
        }
      }
    } else if (hcls_ == cls_[x.t] || hcls_ == class_of(x.r) || hcls_ == class_of(x.h)) {
      s = 0;
    } else {
      ++three_count.calls;
      s = side_of_three_point(plane(x.t), plane(x.r), plane(x.h), H_, three_count.fallbacks);
    }
  }
  stamp_[v] = cur_;
  memo_[v] = static_cast<std::int8_t>(s);
  return s;
}

// 1 front, -1 back, 0 in the plane, 2 cut (vertex signs left in sg_).
int FragmentStore::classify(const std::uint32_t* f) {
  // A fragment lies inside its source triangle: if the triangle does not straddle the plane,
  // neither does the fragment, and its made vertices need no look.
  const Tri& tr = D.tris[f[0]];
  int s0 = vside(tr[0]), s1 = vside(tr[1]), s2 = vside(tr[2]);
  bool pos = s0 > 0 || s1 > 0 || s2 > 0, neg = s0 < 0 || s1 < 0 || s2 < 0;
  if (!(pos && neg)) return pos ? 1 : (neg ? -1 : 0);
  std::uint32_t n = f[1];
  sg_.resize(n);
  pos = neg = false;
  for (std::uint32_t i = 0; i < n; ++i) {
    int s = vside(f[2 + 2 * i]);
    sg_[i] = static_cast<std::int8_t>(s);
    pos |= s > 0;
    neg |= s < 0;
  }
  if (pos && neg) return 2;
  return pos ? 1 : (neg ? -1 : 0);
}

std::uint32_t FragmentStore::new_vertex(std::uint32_t t, std::uint32_t support) {
  SplitVertex x{};
  x.t = t;
  x.h = hid_;
  // Rounded position: splitter heuristics only in the exact kernel; the point itself in the
  // inexact one.
  Vec3 ap;
  if (support & kEdgeBit) {
    x.kind = 0;
    x.k = static_cast<std::uint8_t>(support & 3u);
    ap = edge_plane_point(D.points[D.tris[t][x.k]], D.points[D.tris[t][(x.k + 1) % 3]], H_);
  } else {
    x.kind = 1;
    x.r = support;
    const Tri& tr = D.tris[t];
    Vec3 centre = (1.0 / 3.0) * (D.points[tr[0]] + D.points[tr[1]] + D.points[tr[2]]);
    ap = three_plane_point(plane(t), plane(support), H_, centre);
  }
  sv_.push_back(x);
  approx_.push_back(ap);
  stamp_.push_back(cur_);
  memo_.push_back(0);  // it lies in the current plane
  return nP_ + static_cast<std::uint32_t>(sv_.size() - 1);
}

// Cuts a fragment in two along the current plane (signs in sg_). Edge supports: a piece keeps
// the support of every original edge it keeps part of; the new edge lies in the plane.
void FragmentStore::cut(const std::uint32_t* f, std::vector<std::uint32_t>& front,
                        std::vector<std::uint32_t>& back) {
  std::uint32_t t = f[0], n = f[1];
  // Each piece is written in place after a two-word header (triangle, corner count), filled in
  // at the end: at most 2n corners per piece (an edge gives at most its start and a crossing).
  const std::size_t f0 = front.size(), b0 = back.size();
  front.resize(f0 + 2 + 4 * std::size_t(n));
  back.resize(b0 + 2 + 4 * std::size_t(n));
  std::uint32_t* pf = front.data() + f0 + 2;
  std::uint32_t* pb = back.data() + b0 + 2;
  std::uint32_t* const pf0 = pf;
  std::uint32_t* const pb0 = pb;
  for (std::uint32_t i = 0; i < n; ++i) {
    std::uint32_t j = (i + 1) % n;
    std::uint32_t v = f[2 + 2 * i], e = f[3 + 2 * i];
    int si = sg_[i], sj = sg_[j];
    if (si >= 0) *pf++ = v, *pf++ = (si == 0 && sj < 0) ? hid_ : e;
    if (si <= 0) *pb++ = v, *pb++ = (si == 0 && sj > 0) ? hid_ : e;
    if (si * sj < 0) {
      std::uint32_t x = new_vertex(t, e);
      *pf++ = x, *pf++ = si > 0 ? hid_ : e;
      *pb++ = x, *pb++ = si < 0 ? hid_ : e;
    }
  }
  front[f0] = t;
  front[f0 + 1] = static_cast<std::uint32_t>((pf - pf0) / 2);
  front.resize(f0 + 2 + static_cast<std::size_t>(pf - pf0));
  back[b0] = t;
  back[b0 + 1] = static_cast<std::uint32_t>((pb - pb0) / 2);
  back.resize(b0 + 2 + static_cast<std::size_t>(pb - pb0));
}

Partition FragmentStore::run(const std::vector<std::uint32_t>& buf, bool absorb_class,
                             std::vector<std::uint32_t>& front, std::vector<std::uint32_t>& back) {
  Partition p;
  if (absorb_class) {
    // Every corner of a triangle in the splitter's plane class is in the plane: say so before
    // any arithmetic, so neighbours touching them need no exact evaluation.
    for (std::size_t o = 0; o < buf.size(); o += 2 + 2 * buf[o + 1])
      if (cls_[buf[o]] == hcls_)
        for (std::uint32_t v : D.tris[buf[o]]) {
          stamp_[v] = cur_;
          memo_[v] = 0;
        }
  }
  // Consecutive fragments going to the same side are copied as one run: the fragments are in
  // spatial order, so runs are long, and one insert per fragment (with its memmove) was 3-5% of
  // a 1.2M-triangle build.
  std::size_t run_begin = 0, run_end = 0;
  int run_side = 0;
  auto flush = [&] {
    if (run_end > run_begin) {
      std::vector<std::uint32_t>& out = run_side > 0 ? front : back;
      out.insert(out.end(), buf.data() + run_begin, buf.data() + run_end);
    }
    run_begin = run_end = 0;
  };
  for (std::size_t o = 0; o < buf.size(); o += 2 + 2 * buf[o + 1]) {
    const std::uint32_t* f = &buf[o];
    std::size_t len = 2 + 2 * f[1];
    if (absorb_class && cls_[f[0]] == hcls_) {
      ++p.coplanar;
      continue;
    }
    const int c = classify(f);
    if (c == 1 || c == -1) {
      (c > 0 ? p.front : p.back)++;
      if (c != run_side || run_end != o) {
        flush();
        run_side = c;
        run_begin = o;
      }
      run_end = o + len;
    } else if (c == 0) {
      ++p.coplanar;
    } else {
      flush();  // the pieces of a cut follow what went to each side before them
      cut(f, front, back);
      ++p.front;
      ++p.back;
      ++splits;
    }
  }
  flush();
  return p;
}

Partition FragmentStore::partition(const std::vector<std::uint32_t>& buf, std::uint32_t t,
                                   std::vector<std::uint32_t>& front, std::vector<std::uint32_t>& back) {
  set_plane(t);
  return run(buf, true, front, back);
}

Partition FragmentStore::partition_free(const std::vector<std::uint32_t>& buf, int axis, double value,
                                        std::vector<std::uint32_t>& front,
                                        std::vector<std::uint32_t>& back) {
  free_->push_back({value, axis});
  undo_sv_ = sv_.size();
  undo_splits_ = splits;
  set_plane(nT_ + static_cast<std::uint32_t>(free_->size() - 1));
  return run(buf, false, front, back);
}

void FragmentStore::undo_free() {
  free_->pop_back();
  sv_.resize(undo_sv_);
  approx_.resize(undo_sv_);
  stamp_.resize(nP_ + undo_sv_);
  memo_.resize(nP_ + undo_sv_);
  splits = undo_splits_;
}

std::size_t FragmentStore::bytes() const {
  return sv_.capacity() * sizeof(SplitVertex) + approx_.capacity() * sizeof(Vec3) +
         stamp_.capacity() * 5 + cls_own_.capacity() * 4 + nbr_own_.capacity() * 4;
}

}  // namespace hulk::bspi
