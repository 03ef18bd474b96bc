// Overlaps between solids: do their interiors intersect? Touching (shared faces, edges,
// vertices of adjacent formations) is not an overlap. Every verdict "overlap" rests on an exact
// proof of a point in both interiors:
//  - crossing: two triangles whose relative interiors cross transversally (positive-length
//    intersection, each triangle strictly on both sides of the other's plane);
//  - coincident: coplanar triangles overlapping in area with the same outward side;
//  - wedge: at an edge both solids share, a face of one lies strictly inside the other's
//    dihedral wedge;
//  - inside vertex: a vertex of one solid strictly inside the other (one per shell, which finds
//    containment, plus the vertices of every touching triangle pair);
//  - witness: near a touching pair, a sample point strictly inside both (exact side tests).
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include <algorithm>
#include <map>
#include <mutex>

#include "check_internal.hpp"
#include "check_kernel.hpp"
#include "hulk/common/parallel.hpp"

namespace hulk {
namespace {

using detail::IdTri;
using detail::K;
using detail::P3;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
struct SolidData {
  detail::Prepared prep;
  std::vector<Tri> gtris;  // triangles in global point ids (shared across solids)
  struct Edge {
    std::uint64_t key;       // (min gid << 32) | max gid
    std::uint32_t t_up, t_down;  // triangle running min->max, and max->min
    bool operator<(const Edge& o) const { return key < o.key; }
  };
  std::vector<Edge> edges;
  std::vector<Box3> shell_box;
  std::unique_ptr<detail::InsideTester> inside;
  Box3 box;
  // Decided free of self-intersections, degenerate and duplicate triangles by its check: then a
  // triangle of another unit that repeats one of its triangles reversed meets none of its
  // triangles beyond shared corners and edges (see reversed_twins in check_internal.hpp).
  bool clean = false;
  std::vector<std::uint32_t> twin_unit;  // per triangle: the unit holding its reversed twin, or kNone
  std::size_t owner = 0;             // index of the solid this part belongs to
  std::vector<std::uint32_t> to_solid;  // triangle index in the owner (empty: identity)
  std::uint32_t solid_tri(std::uint32_t t) const { return to_solid.empty() ? t : to_solid[t]; }
};

IdTri id_tri(const SolidData& s, std::size_t t) {
  const Tri& f = s.prep.tris[t];
  return {{detail::to_p3(s.prep.points[f[0]]), detail::to_p3(s.prep.points[f[1]]),
           detail::to_p3(s.prep.points[f[2]])},
          s.gtris[t]};
}

// Two non-degenerate coplanar triangles: sign of their orientation in a common projection, and
// whether their interiors overlap (no edge line weakly separates them).
struct Coplanar {
  bool same_orientation;
  bool area_overlap;
};
Coplanar coplanar_relation(const IdTri& a, const IdTri& b) {
  using P2 = K::Point_2;
  auto proj = [](const P3& p, int drop) {
    return drop == 0 ? P2(p.y(), p.z()) : drop == 1 ? P2(p.z(), p.x()) : P2(p.x(), p.y());
  };
  int drop = 0;
  std::array<P2, 3> pa, pb;
  CGAL::Orientation oa = CGAL::COLLINEAR;
  for (drop = 0; drop < 3 && oa == CGAL::COLLINEAR; ++drop) {
    for (int k = 0; k < 3; ++k) pa[k] = proj(a.p[k], drop);
    oa = CGAL::orientation(pa[0], pa[1], pa[2]);
  }
  --drop;
  for (int k = 0; k < 3; ++k) pb[k] = proj(b.p[k], drop);
  CGAL::Orientation ob = CGAL::orientation(pb[0], pb[1], pb[2]);
  Coplanar r{oa == ob, true};
  if (oa == CGAL::CLOCKWISE) std::swap(pa[1], pa[2]);
  if (ob == CGAL::CLOCKWISE) std::swap(pb[1], pb[2]);
  auto separated = [](const std::array<P2, 3>& s, const std::array<P2, 3>& o) {
    for (int e = 0; e < 3; ++e) {
      bool all_out = true;
      for (int k = 0; k < 3 && all_out; ++k)
        all_out = CGAL::orientation(s[e], s[(e + 1) % 3], o[k]) != CGAL::LEFT_TURN;
      if (all_out) return true;
    }
    return false;
  };
  r.area_overlap = !separated(pa, pb) && !separated(pb, pa);
  return r;
}

bool positive_length_intersection(const IdTri& a, const IdTri& b) {
  CGAL::Cartesian_converter<K, EK> conv;
  auto res = CGAL::intersection(conv(K::Triangle_3(a.p[0], a.p[1], a.p[2])),
                                conv(K::Triangle_3(b.p[0], b.p[1], b.p[2])));
  if (!res) return false;
  if (const EK::Segment_3* s = boost::get<EK::Segment_3>(&*res)) return !s->is_degenerate();
  return false;
}

enum class PairKind { None, Crossing, Coincident, Contact };

PairKind classify(const IdTri& a, const IdTri& b) {
  int ia[3], ib[3];
  const int n = detail::shared_corners(a, b, ia, ib);
  if (n == 3) {
    // Same cyclic order <=> same orientation.
    const int j = ib[0];  // position in b of a's corner ia[0]
    const bool same = b.id[(j + 1) % 3] == a.id[(ia[0] + 1) % 3];
    return same ? PairKind::Coincident : PairKind::None;
  }
  if (n == 2) {
    const P3& p = a.p[ia[0]];
    const P3& q = a.p[ia[1]];
    const P3& r = a.p[3 - ia[0] - ia[1]];
    const P3& s = b.p[3 - ib[0] - ib[1]];
    if (detail::orientation(p, q, r, s) != CGAL::COPLANAR) return PairKind::None;  // wedge test
    if (detail::coplanar_orientation(p, q, r, s) != CGAL::POSITIVE) return PairKind::None;
    return coplanar_relation(a, b).same_orientation ? PairKind::Coincident : PairKind::None;
  }
  if (n == 1 ? !detail::intersect_beyond_shared(a, b)
             : !detail::triangles_meet(a.p, b.p))
    return PairKind::None;
  int pos_a = 0, neg_a = 0, pos_b = 0, neg_b = 0;
  for (int k = 0; k < 3; ++k) {
    auto o = detail::orientation(b.p[0], b.p[1], b.p[2], a.p[k]);
    pos_a += o == CGAL::POSITIVE;
    neg_a += o == CGAL::NEGATIVE;
    o = detail::orientation(a.p[0], a.p[1], a.p[2], b.p[k]);
    pos_b += o == CGAL::POSITIVE;
    neg_b += o == CGAL::NEGATIVE;
  }
  if (pos_a + neg_a == 0) {
    Coplanar c = coplanar_relation(a, b);
    if (!c.area_overlap) return PairKind::Contact;
    return c.same_orientation ? PairKind::Coincident : PairKind::None;
  }
  if (pos_a && neg_a && pos_b && neg_b && positive_length_intersection(a, b)) return PairKind::Crossing;
  return PairKind::Contact;
}

// Is the point x strictly inside the solid's dihedral wedge at edge pq, whose faces are
// (p, q, r1) and (q, p, r2), both outward oriented?
bool inside_wedge(const P3& p, const P3& q, const P3& r1, const P3& r2, const P3& x) {
  const auto c = detail::orientation(p, q, r1, r2);
  const bool in1 = detail::orientation(p, q, r1, x) == CGAL::NEGATIVE;
  const bool in2 = detail::orientation(q, p, r2, x) == CGAL::NEGATIVE;
  if (c == CGAL::NEGATIVE) return in1 && in2;
  if (c == CGAL::POSITIVE) return in1 || in2;
  if (detail::coplanar_orientation(p, q, r1, r2) == CGAL::NEGATIVE) return in1;  // flat
  return false;  // folded onto itself: a self-intersection, reported by check_solid
}

P3 third_corner(const SolidData& s, std::uint32_t t, std::uint64_t key) {
  const std::uint32_t lo = static_cast<std::uint32_t>(key >> 32), hi = static_cast<std::uint32_t>(key);
  for (int c = 0; c < 3; ++c)
    if (s.gtris[t][c] != lo && s.gtris[t][c] != hi) return detail::to_p3(s.prep.points[s.prep.tris[t][c]]);
  return P3();
}

P3 corner_by_gid(const SolidData& s, std::uint32_t t, std::uint32_t gid) {
  for (int c = 0; c < 3; ++c)
    if (s.gtris[t][c] == gid) return detail::to_p3(s.prep.points[s.prep.tris[t][c]]);
  return P3();
}

void wedge_tests(const SolidData& A, const SolidData& B, Overlap& ov, std::size_t examples) {
  std::size_t i = 0, j = 0;
  while (i < A.edges.size() && j < B.edges.size()) {
    if (A.edges[i].key < B.edges[j].key) { ++i; continue; }
    if (B.edges[j].key < A.edges[i].key) { ++j; continue; }
    const auto& ea = A.edges[i];
    const auto& eb = B.edges[j];
    const std::uint32_t lo = static_cast<std::uint32_t>(ea.key >> 32), hi = static_cast<std::uint32_t>(ea.key);
    const P3 p = corner_by_gid(A, ea.t_up, lo), q = corner_by_gid(A, ea.t_up, hi);
    const P3 ra1 = third_corner(A, ea.t_up, ea.key), ra2 = third_corner(A, ea.t_down, ea.key);
    const P3 rb1 = third_corner(B, eb.t_up, eb.key), rb2 = third_corner(B, eb.t_down, eb.key);
    auto note = [&](std::uint32_t ta, std::uint32_t tb) {
      ++ov.wedge_edges;
      detail::keep_smallest(ov.examples, {ta, tb}, examples);
    };
    if (inside_wedge(p, q, ra1, ra2, rb1)) note(ea.t_up, eb.t_up);
    else if (inside_wedge(p, q, ra1, ra2, rb2)) note(ea.t_up, eb.t_down);
    else if (inside_wedge(p, q, rb1, rb2, ra1)) note(ea.t_up, eb.t_up);
    else if (inside_wedge(p, q, rb1, rb2, ra2)) note(ea.t_down, eb.t_up);
    ++i;
    ++j;
  }
}

// Sample points near a triangle, on both sides of it (double constructions: each is only a
// candidate, proven by exact side tests).
std::vector<Vec3> witness_candidates(const SolidData& s, std::uint32_t t) {
  Vec3 a = s.prep.points[s.prep.tris[t][0]], b = s.prep.points[s.prep.tris[t][1]],
       c = s.prep.points[s.prep.tris[t][2]];
  Vec3 g = (1.0 / 3.0) * (a + b + c);
  Vec3 n = cross(b - a, c - a);
  double len = std::sqrt(dot(n, n));
  double size = std::sqrt(std::max({dot(b - a, b - a), dot(c - a, c - a), dot(c - b, c - b)}));
  std::vector<Vec3> out{g};
  if (len > 0)
    for (double f : {1e-6, 1e-3})
      for (double sg : {-1.0, 1.0}) out.push_back(g + (sg * f * size / len) * n);
  return out;
}

}  // namespace

std::string Overlap::kind() const {
  std::vector<std::string> parts;
  if (crossing_pairs) parts.push_back("surfaces cross");
  if (coincident_pairs) parts.push_back("coincident faces on the same side");
  if (wedge_edges) parts.push_back("a face enters the other solid at a shared edge");
  if (a_in_b && !crossing_pairs && !coincident_pairs && !wedge_edges) parts.push_back("first lies inside second");
  else if (b_in_a && !crossing_pairs && !coincident_pairs && !wedge_edges) parts.push_back("second lies inside first");
  else if (a_in_b || b_in_a) parts.push_back("vertices inside the other solid");
  if (witness_points && parts.empty()) parts.push_back("interiors meet near a touching contact");
  std::string s;
  for (auto& p : parts) s += (s.empty() ? "" : "; ") + p;
  return s;
}

namespace {

// The overlap test of one pair of units (A before B), evidence in unit triangle indices mapped
// to the inputs' indices. `side(u, p)` is the exact inside test of unit u.
struct PairResult {
  Overlap ov;
  std::vector<std::array<std::size_t, 2>> examples;
  bool proven() const {
    return ov.crossing_pairs || ov.coincident_pairs || ov.wedge_edges || ov.a_in_b || ov.b_in_a ||
           ov.witness_points;
  }
};

bool boxes_meet(const Box3& a, const Box3& b) {
  for (int d = 0; d < 3; ++d)
    if (a.lo[d] > b.hi[d] || b.lo[d] > a.hi[d]) return false;
  return true;
}

// Boxes of the triangles of s that meet `other`, appended to `boxes` with their triangles;
// without the triangles whose reversed twin is in unit `drop` (kNone: keep all).
void boxes_of(const SolidData& s, const Box3& other, std::uint32_t drop, std::vector<Box3>& boxes,
              std::vector<std::uint32_t>& tri) {
  for (std::size_t t = 0; t < s.prep.tris.size(); ++t) {
    if (s.prep.skip[t] || (drop != detail::kNone && s.twin_unit[t] == drop)) continue;
    Box3 b;
    for (int c = 0; c < 3; ++c) b.add(s.prep.points[s.prep.tris[t][c]]);
    if (!boxes_meet(b, other)) continue;
    boxes.push_back(b);
    tri.push_back(static_cast<std::uint32_t>(t));
  }
}

template <class SideFn>
PairResult test_pair(const SolidData& A, const SolidData& B, std::size_t x, std::size_t y, const SideFn& side,
                     std::size_t max_examples) {
  PairResult res;
  Overlap& ov = res.ov;
  std::vector<std::array<std::uint32_t, 2>> contacts;
  auto example = [&](std::uint32_t ta, std::uint32_t tb) {
    detail::keep_smallest(res.examples, {A.solid_tri(ta), B.solid_tri(tb)}, max_examples);
  };
  std::vector<Box3> boxes;
  std::vector<std::uint32_t> tri;
  // A triangle of A whose reversed twin is in a clean B classifies as None against every
  // triangle of B (reversed_twins), and the other way round: such triangles are left out.
  const std::uint32_t ux = static_cast<std::uint32_t>(x), uy = static_cast<std::uint32_t>(y);
  boxes_of(A, B.box, B.clean ? uy : detail::kNone, boxes, tri);
  const std::size_t na = boxes.size();
  boxes_of(B, A.box, A.clean ? ux : detail::kNone, boxes, tri);
  std::vector<std::uint8_t> group(boxes.size(), 0);
  std::fill(group.begin() + static_cast<std::ptrdiff_t>(na), group.end(), 1);
  detail::for_box_pairs(boxes, group, 1, [&](unsigned, std::uint32_t i, std::uint32_t j) {
    const std::uint32_t ta = tri[i], tb = tri[j];  // i < j: i is in A
    switch (classify(id_tri(A, ta), id_tri(B, tb))) {
      case PairKind::Crossing: ++ov.crossing_pairs; example(ta, tb); break;
      case PairKind::Coincident: ++ov.coincident_pairs; example(ta, tb); break;
      case PairKind::Contact: contacts.push_back({ta, tb}); break;
      case PairKind::None: break;
    }
  });
  {
    Overlap w;
    wedge_tests(A, B, w, max_examples);
    ov.wedge_edges = w.wedge_edges;
    for (auto& e : w.examples) example(static_cast<std::uint32_t>(e[0]), static_cast<std::uint32_t>(e[1]));
  }
  std::sort(contacts.begin(), contacts.end());

  // Vertices strictly inside the other unit: one per shell (finds containment), then the
  // vertices of touching pairs, then sample points near touching pairs.
  // A shell with a vertex outside the other's box is not contained in it (crossings are
  // found above), so only shells inside the other's box are probed.
  auto probe_shells = [&](const SolidData& S, const SolidData& O, std::size_t other, bool& flag) {
    // Every vertex of a shell is in O's box exactly when the shell's box is.
    std::vector<std::uint8_t> done(S.prep.shells, 0);
    std::vector<int> tries(S.prep.shells, 0);
    std::size_t open = 0;
    for (std::size_t sh = 0; sh < S.prep.shells; ++sh) {
      done[sh] = !(O.box.contains(S.shell_box[sh].lo) && O.box.contains(S.shell_box[sh].hi));
      open += !done[sh];
    }
    for (std::size_t t = 0; t < S.prep.tris.size() && open; ++t) {
      std::uint32_t sh = S.prep.shell[t];
      if (sh == detail::kNone || done[sh]) continue;
      for (int c = 0; c < 3 && !done[sh]; ++c) {
        const int where = side(other, S.prep.points[S.prep.tris[t][c]]);
        if (where != 0 || ++tries[sh] > 64) {
          done[sh] = 1;
          --open;
        }
        if (where > 0) { flag = true; ++ov.inside_vertices; }
      }
    }
  };
  probe_shells(A, B, y, ov.a_in_b);
  probe_shells(B, A, x, ov.b_in_a);
  if (res.proven() || contacts.empty()) return res;
  std::vector<std::uint32_t> va, vb;
  for (auto& c : contacts) {
    for (int k = 0; k < 3; ++k) va.push_back(A.prep.tris[c[0]][k]);
    for (int k = 0; k < 3; ++k) vb.push_back(B.prep.tris[c[1]][k]);
  }
  for (auto* v : {&va, &vb}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  for (auto v : va)
    if (side(y, A.prep.points[v]) > 0) { ov.a_in_b = true; ++ov.inside_vertices; }
  for (auto v : vb)
    if (side(x, B.prep.points[v]) > 0) { ov.b_in_a = true; ++ov.inside_vertices; }
  constexpr std::size_t kMaxWitnessPairs = 2000;
  for (std::size_t k = 0; k < contacts.size() && k < kMaxWitnessPairs && !ov.a_in_b && !ov.b_in_a && !ov.witness_points; ++k) {
    for (int s = 0; s < 2 && !ov.witness_points; ++s) {
      auto cands = s == 0 ? witness_candidates(A, contacts[k][0]) : witness_candidates(B, contacts[k][1]);
      for (const Vec3& w : cands)
        if (side(x, w) > 0 && side(y, w) > 0) {
          ++ov.witness_points;
          example(contacts[k][0], contacts[k][1]);
          break;
        }
    }
  }
  return res;
}

// Welded points, degenerate/duplicate flags and shells of every unit of input i: the input
// itself, or the files of a multi-part input (see split_parts in check_solid.cpp).
std::vector<std::unique_ptr<SolidData>> prepare_units(const TriangleSoup& soup, std::size_t i,
                                                      const CheckOptions& opt) {
  std::vector<std::unique_ptr<SolidData>> out;
  SolidCheck scratch;
  std::vector<detail::Part> parts = detail::split_parts(soup, opt);
  if (parts.empty()) {
    out.push_back(std::make_unique<SolidData>());
    detail::analyze_topology(soup, opt, out.back()->prep, scratch);
    out.back()->owner = i;
  }
  for (auto& p : parts) {
    out.push_back(std::make_unique<SolidData>());
    out.back()->prep = std::move(p.prep);
    out.back()->owner = i;
    out.back()->to_solid = std::move(p.tri);
  }
  return out;
}

// Triangles in global point ids, boxes, and the unit's edges with one triangle each way (in
// global key order, for the merge of wedge_tests).
void index_edges(SolidData& s, const std::vector<std::uint32_t>& gid) {
  const std::size_t nt = s.prep.tris.size();
  s.gtris.resize(nt);
  s.shell_box.assign(s.prep.shells, Box3{});
  std::vector<std::uint8_t> off_shell(nt, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int c = 0; c < 3; ++c) s.gtris[t][c] = gid[s.prep.tris[t][c]];
    if (s.prep.shell[t] == detail::kNone) {
      off_shell[t] = 1;
      continue;
    }
    for (int c = 0; c < 3; ++c) {
      s.shell_box[s.prep.shell[t]].add(s.prep.points[s.prep.tris[t][c]]);
      s.box.add(s.prep.points[s.prep.tris[t][c]]);
    }
  }
  // The edges from the unit's own point ids (the edge sort's work grows with the largest id, and
  // global ids grow with the model: 10,000 small solids made this quadratic), then keyed and
  // oriented by global ids. The unit's points are distinct, so the map is one-to-one.
  const std::vector<soup::EdgeUse> uses = soup::edge_uses(s.prep.tris, off_shell);
  soup::for_each_edge(uses, [&](std::size_t i, std::size_t j) {
    if (j - i != 2 || uses[i].forward == uses[i + 1].forward) return;
    const std::uint32_t ga = gid[uses[i].a], gb = gid[uses[i].b];
    // The use running from the smaller to the larger global id.
    const bool first_up = uses[i].forward == (ga < gb);
    const soup::EdgeUse& up = first_up ? uses[i] : uses[i + 1];
    const soup::EdgeUse& down = first_up ? uses[i + 1] : uses[i];
    s.edges.push_back({(std::uint64_t(std::min(ga, gb)) << 32) | std::max(ga, gb), up.t, down.t});
  });
  std::sort(s.edges.begin(), s.edges.end());
}

}  // namespace

OverlapReport check_overlaps(const std::vector<TriangleSoup>& solids, const std::vector<SolidCheck>& checks,
                             const CheckOptions& opt) {
  std::vector<const TriangleSoup*> ptrs;
  for (const TriangleSoup& s : solids) ptrs.push_back(&s);
  return check_overlaps(ptrs, checks, opt, {});
}

OverlapReport check_overlaps(const std::vector<const TriangleSoup*>& solids, const std::vector<SolidCheck>& checks,
                             const CheckOptions& opt, const InsideFn& inside) {
  OverlapReport rep;
  const unsigned threads = resolve_threads(opt.threads);
  std::vector<std::size_t> active;
  for (std::size_t i = 0; i < solids.size(); ++i) {
    const SolidCheck& c = checks.at(i);
    if (c.triangles == 0 || !c.closed() || !c.manifold() || !c.oriented() || c.volume_sign <= 0) {
      rep.skipped.push_back(i);
      continue;
    }
    active.push_back(i);
  }
  for (std::size_t x = 0; x < active.size(); ++x)
    for (std::size_t y = x + 1; y < active.size(); ++y)
      rep.pairs_checked += boxes_meet(checks[active[x]].bbox, checks[active[y]].bbox);
  if (active.size() < 2) return rep;
  // Units of each input in input order, prepared in parallel.
  std::vector<std::vector<std::unique_ptr<SolidData>>> per_input(active.size());
  parallel_tasks(active.size(), threads, [&](std::size_t k) {
    CheckOptions one = opt;
    one.threads = 1;
    per_input[k] = prepare_units(*solids[active[k]], active[k], one);
  });
  std::vector<std::unique_ptr<SolidData>> data;
  std::vector<std::uint8_t> whole;  // the unit is its whole input: the caller's oracle applies
  for (auto& units : per_input) {
    for (auto& u : units) {
      whole.push_back(units.size() == 1 && u->to_solid.empty());
      data.push_back(std::move(u));
    }
  }

  // Global exact welding across units, so shared interface points get one id.
  std::vector<std::vector<std::uint32_t>> gid(data.size());
  {
    std::vector<Vec3> all;
    for (const auto& d : data) all.insert(all.end(), d->prep.points.begin(), d->prep.points.end());
    const WeldMap weld = weld_exact(all);
    std::size_t at = 0;
    for (std::size_t u = 0; u < data.size(); ++u) {
      const std::size_t n = data[u]->prep.points.size();
      gid[u].assign(weld.canon.begin() + static_cast<std::ptrdiff_t>(at), weld.canon.begin() + static_cast<std::ptrdiff_t>(at + n));
      at += n;
    }
  }
  parallel_tasks(data.size(), threads, [&](std::size_t u) {
    index_edges(*data[u], gid[u]);
    gid[u] = {};
  });
  for (auto& d : data) {
    const SolidCheck& c = checks[d->owner];
    d->clean = c.self_intersections_checked && !c.self_intersections.any() && !c.degenerate.any() &&
               !c.duplicate.any();
  }
  {
    std::vector<const std::vector<Tri>*> tris;
    std::vector<const std::vector<std::uint8_t>*> skip;
    for (auto& d : data) {
      tris.push_back(&d->gtris);
      skip.push_back(&d->prep.skip);
    }
    std::vector<std::vector<std::uint32_t>> twins = detail::reversed_twins(tris, skip);
    for (std::size_t u = 0; u < data.size(); ++u) data[u]->twin_unit = std::move(twins[u]);
  }

  // Exact inside tests: the caller's oracle for whole inputs, else a Surface_mesh tester built
  // on first use (once, whichever pair task asks first).
  std::vector<std::once_flag> built(data.size());
  auto side = [&](std::size_t u, Vec3 p) -> int {
    if (inside && whole[u]) return inside(data[u]->owner, p);
    SolidData& s = *data[u];
    std::call_once(built[u], [&] {
      s.inside = std::make_unique<detail::InsideTester>(s.prep.points, s.prep.tris, std::vector<std::uint32_t>{});
    });
    return s.inside->side(p);
  };

  // Pairs as tasks, the largest first; results merged in pair order (any thread count gives
  // the same report).
  std::vector<std::array<std::size_t, 2>> pairs;
  for (std::size_t x = 0; x < data.size(); ++x)
    for (std::size_t y = x + 1; y < data.size(); ++y)
      if (data[x]->owner != data[y]->owner && boxes_meet(data[x]->box, data[y]->box)) pairs.push_back({x, y});
  std::vector<std::size_t> order(pairs.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  auto cost = [&](std::size_t k) { return data[pairs[k][0]]->prep.tris.size() + data[pairs[k][1]]->prep.tris.size(); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return cost(a) > cost(b); });
  std::vector<PairResult> results(pairs.size());
  parallel_tasks(pairs.size(), threads, [&](std::size_t k) {
    const auto [x, y] = pairs[order[k]];
    results[order[k]] = test_pair(*data[x], *data[y], x, y, side, opt.examples);
  });

  std::map<std::pair<std::size_t, std::size_t>, Overlap> found;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const PairResult& pr = results[k];
    if (!pr.proven()) continue;
    const SolidData& A = *data[pairs[k][0]];
    const SolidData& B = *data[pairs[k][1]];
    const Overlap& ov = pr.ov;
    // Store under (owner a, owner b) with a < b, merging the parts' evidence.
    const bool swap = A.owner > B.owner;
    Overlap& o = found[{std::min(A.owner, B.owner), std::max(A.owner, B.owner)}];
    o.a = std::min(A.owner, B.owner);
    o.b = std::max(A.owner, B.owner);
    o.crossing_pairs += ov.crossing_pairs;
    o.coincident_pairs += ov.coincident_pairs;
    o.wedge_edges += ov.wedge_edges;
    o.inside_vertices += ov.inside_vertices;
    o.witness_points += ov.witness_points;
    o.a_in_b = o.a_in_b || (swap ? ov.b_in_a : ov.a_in_b);
    o.b_in_a = o.b_in_a || (swap ? ov.a_in_b : ov.b_in_a);
    for (auto e : pr.examples) {
      if (swap) std::swap(e[0], e[1]);
      detail::keep_smallest(o.examples, e, opt.examples);
    }
  }
  for (auto& [key, o] : found) rep.overlaps.push_back(std::move(o));
  return rep;
}

}  // namespace hulk
