// The per-quadrant passes of a cycle on the p8est forest: the face-neighbour material test, the
// merge safety test, and the refine/coarsen callbacks that carry materials over an adapt.
#include <p8est_bits.h>
#include <p8est_iterate.h>

#include <algorithm>
#include <stdexcept>

#include "p4est_internal.hpp"

namespace hulk::p4est::detail {

Box3 octant_box(const Forest& g, const Octant& o) {
  const std::uint64_t s = g.edge(o.level);
  Box3 b;
  b.lo = {g.coord(0, o.x), g.coord(1, o.y), g.coord(2, o.z)};
  b.hi = {g.coord(0, o.x + s), g.coord(1, o.y + s), g.coord(2, o.z + s)};
  return b;
}

Vec3 octant_centre(const Forest& g, const Octant& o) {
  const std::uint64_t s = g.edge(o.level);
  const std::uint64_t c[3] = {2 * std::uint64_t(o.x) + s, 2 * std::uint64_t(o.y) + s, 2 * std::uint64_t(o.z) + s};
  const Vec3 h = g.lattice_spacing();
  Vec3 p;
  for (int a = 0; a < 3; ++a) p[a] = g.box().lo[a] + double(c[a]) * (0.5 * h[a]);
  return p;
}

// ---- adapt callbacks --------------------------------------------------------------------

int refine_flagged(p8est_t* p, p4est_topidx_t, p8est_quadrant_t* q) {
  return data(q).flag == kRefine && q->level < context(p).max_level;
}

void replace_refined(p8est_t* p, p4est_topidx_t t, int, p8est_quadrant_t* out[], int nin, p8est_quadrant_t* in[]) {
  Context& c = context(p);
  const QData parent = data(out[0]);
  const bool meets = c.classify && c.model->surface_meets(octant_box(*c.geometry, octant_of(c, t, out[0])));
  for (int i = 0; i < nin; ++i) {
    QData d;
    if (meets && c.classify) {
      d.material = c.model->material_at(octant_centre(*c.geometry, octant_of(c, t, in[i])));
      ++c.queries;
    } else {
      d.material = parent.material;
    }
    data(in[i]) = d;
  }
  ++c.refined;
}

int coarsen_flagged(p8est_t*, p4est_topidx_t, p8est_quadrant_t* q[]) {
  for (int i = 0; i < P8EST_CHILDREN; ++i) {
    const QData& d = data(q[i]);
    if (d.flag != kCoarsen || d.fresh || d.unsafe) return 0;
  }
  return 1;
}

void replace_coarsened(p8est_t* p, p4est_topidx_t t, int, p8est_quadrant_t* out[], int, p8est_quadrant_t* in[]) {
  Context& c = context(p);
  const Octant m = octant_of(c, t, in[0]);
  QData d;
  // The merged cell takes child 0's material when no surface meets it (the serial Coarsened rule).
  if (c.classify && c.model->surface_meets(octant_box(*c.geometry, m))) {
    d.material = c.model->material_at(octant_centre(*c.geometry, m));
    ++c.queries;
  } else {
    d.material = data(out[0]).material;
  }
  data(in[0]) = d;
  ++c.merged;
}

// ---- face-neighbour materials -----------------------------------------------------------

namespace {

struct DiffersPass {
  const std::vector<QData>* ghost_data = nullptr;
};

struct SideQuad {
  QData* local = nullptr;  // null for a ghost
  std::int32_t material = 0;
  bool known = false;
};

SideQuad side_quad(const DiffersPass& pass, p8est_quadrant_t* q, int is_ghost, p4est_locidx_t id) {
  SideQuad s;
  if (!q) return s;  // a remote quadrant outside the ghost layer: touches no local quadrant here
  if (is_ghost) {
    s.material = (*pass.ghost_data)[static_cast<std::size_t>(id)].material;
  } else {
    s.local = &data(q);
    s.material = s.local->material;
  }
  s.known = true;
  return s;
}

void differs_face(p8est_iter_face_info_t* info, void* user) {
  if (info->sides.elem_count < 2) return;  // domain boundary
  const DiffersPass& pass = *static_cast<DiffersPass*>(user);
  SideQuad q[2][4];
  int count[2] = {0, 0};
  for (int s = 0; s < 2; ++s) {
    auto* side = static_cast<p8est_iter_face_side_t*>(sc_array_index_int(&info->sides, s));
    if (side->is_hanging) {
      for (int i = 0; i < 4; ++i)
        q[s][i] = side_quad(pass, side->is.hanging.quad[i], side->is.hanging.is_ghost[i], side->is.hanging.quadid[i]);
      count[s] = 4;
    } else {
      q[s][0] = side_quad(pass, side->is.full.quad, side->is.full.is_ghost, side->is.full.quadid);
      count[s] = 1;
    }
  }
  // A full side touches every quadrant of the other side; two hanging sides cannot meet.
  for (int i = 0; i < count[0]; ++i)
    for (int j = 0; j < count[1]; ++j) {
      const SideQuad &a = q[0][i], &b = q[1][j];
      if (!a.known || !b.known || a.material == b.material) continue;
      if (a.local) a.local->differs = 1;
      if (b.local) b.local->differs = 1;
    }
}

}  // namespace

std::uint64_t mark_differs(p8est_t* p, std::uint64_t& bytes) {
  for_each_local(p, [](p4est_topidx_t, p8est_quadrant_t* q) { data(q).differs = 0; });
  p8est_ghost_t* ghost = p8est_ghost_new(p, P8EST_CONNECT_FACE);
  std::vector<QData> ghost_data(ghost->ghosts.elem_count);
  p8est_ghost_exchange_data(p, ghost, ghost_data.data());
  DiffersPass pass{&ghost_data};
  p8est_iterate(p, ghost, &pass, nullptr, differs_face, nullptr, nullptr);
  const std::uint64_t n = ghost->ghosts.elem_count;
  bytes += n * (sizeof(p8est_quadrant_t) + sizeof(QData));
  p8est_ghost_destroy(ghost);
  return n;
}

// ---- merge safety -----------------------------------------------------------------------

std::uint64_t mark_unsafe_merges(p8est_t* p, Balance balance, std::uint64_t& bytes) {
  Context& c = context(p);
  // Every leaf touching a local leaf (faces, edges, corners) is local or in the full ghost layer.
  p8est_ghost_t* ghost = p8est_ghost_new(p, P8EST_CONNECT_FULL);
  std::vector<Octant> near;
  near.reserve(static_cast<std::size_t>(p->local_num_quadrants) + ghost->ghosts.elem_count);
  for_each_local(p, [&](p4est_topidx_t t, p8est_quadrant_t* q) { near.push_back(octant_of(c, t, q)); });
  for (std::size_t i = 0; i < ghost->ghosts.elem_count; ++i) {
    const auto* g = p8est_quadrant_array_index(&ghost->ghosts, i);
    near.push_back(octant_of(c, g->p.piggy3.which_tree, g));
  }
  const std::uint64_t received = ghost->ghosts.elem_count;
  bytes += received * sizeof(p8est_quadrant_t);
  p8est_ghost_destroy(ghost);
  std::sort(near.begin(), near.end(), [](const Octant& a, const Octant& b) { return morton_less(a, b); });
  // The leaf containing finest-lattice cell (x,y,z): the last one anchored at or before it in
  // Morton order (leaves are disjoint, so nothing else can lie between).
  auto level_at = [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    auto it = std::upper_bound(near.begin(), near.end(), 0, [&](int, const Octant& o) {
      return morton_less(x, y, z, o.x, o.y, o.z);
    });
    if (it == near.begin()) throw std::logic_error("p4est merge test: no leaf at a neighbour point");
    const Octant& o = *std::prev(it);
    const std::uint32_t s = c.geometry->edge(o.level);
    if (x - o.x >= s || y - o.y >= s || z - o.z >= s)
      throw std::logic_error("p4est merge test: a neighbour point lies outside the ghost layer");
    return int(o.level);
  };
  const Forest& g = *c.geometry;
  auto candidate = [](const p8est_quadrant_t* q) {
    const QData& d = data(q);
    return d.flag == kCoarsen && !d.fresh;
  };
  for (p4est_topidx_t t = p->first_local_tree; t <= p->last_local_tree; ++t) {
    sc_array_t* quads = &p8est_tree_array_index(p->trees, t)->quadrants;
    for (std::size_t i = 0; i < quads->elem_count; ++i) data(p8est_quadrant_array_index(quads, i)).unsafe = 0;
    // Only whole families of candidates can merge; the partition keeps a family on one rank.
    for (std::size_t i = 0; i + P8EST_CHILDREN <= quads->elem_count; ++i) {
      p8est_quadrant_t* first = p8est_quadrant_array_index(quads, i);
      if (first->level == 0 || p8est_quadrant_child_id(first) != 0 || !p8est_quadrant_is_familyv(first)) continue;
      bool all = true;
      for (int k = 0; k < P8EST_CHILDREN && all; ++k) all = candidate(first + k);
      if (!all) continue;
      // The same-size octants around the family's block (faces only in face mode), as
      // plan_adapt tests them; each is probed at its finest cell next to the block: the leaf
      // there is finer than the octant iff the octant is split.
      const Octant f = octant_of(c, t, first);
      const std::int64_t s = g.edge(f.level), at[3] = {f.x, f.y, f.z};
      bool unsafe = false;
      for (int w = -1; w <= 2 && !unsafe; ++w)
        for (int v = -1; v <= 2 && !unsafe; ++v)
          for (int u = -1; u <= 2 && !unsafe; ++u) {
            const int d[3] = {u, v, w};
            const int outside = (u < 0 || u > 1) + (v < 0 || v > 1) + (w < 0 || w > 1);
            if (outside == 0 || (balance == Balance::Face && outside != 1)) continue;
            std::int64_t probe[3];
            bool inside_domain = true;
            for (int a = 0; a < 3; ++a) {
              probe[a] = d[a] < 0 ? at[a] - 1 : at[a] + d[a] * s;
              if (probe[a] < 0 || probe[a] >= std::int64_t(g.lattice_extent(a))) inside_domain = false;
            }
            if (inside_domain &&
                level_at(std::uint32_t(probe[0]), std::uint32_t(probe[1]), std::uint32_t(probe[2])) > f.level)
              unsafe = true;
          }
      data(first).unsafe = unsafe;
      i += P8EST_CHILDREN - 1;
    }
  }
  return received;
}

}  // namespace hulk::p4est::detail
