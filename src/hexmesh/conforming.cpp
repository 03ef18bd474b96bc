// Conforming conversion: the per-cell classification, the cells split in parallel ranges
// (conforming_split.cpp), and the ranges merged in cell order.
#include "hulk/hexmesh/conforming.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <tuple>

#include "hulk/common/huge_pages.hpp"
#include "hulk/common/parallel.hpp"
#include "conforming_split.hpp"

namespace hulk {

std::string ConformingMesh::material_name(std::int32_t id) const {
  return hulk::material_name(materials_, id);
}

__int128 orient_lattice(const std::array<std::uint32_t, 3>& a, const std::array<std::uint32_t, 3>& b,
                        const std::array<std::uint32_t, 3>& c, const std::array<std::uint32_t, 3>& d) {
  __int128 u[3], v[3], w[3];
  for (int i = 0; i < 3; ++i) {
    u[i] = std::int64_t(b[i]) - std::int64_t(a[i]);
    v[i] = std::int64_t(c[i]) - std::int64_t(a[i]);
    w[i] = std::int64_t(d[i]) - std::int64_t(a[i]);
  }
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
         u[2] * (v[0] * w[1] - v[1] * w[0]);
}

// Conversion in three passes: classification per cell (parallel), the cells' elements per
// range of cells with range-local new nodes (parallel), then new nodes numbered in cell order
// (serial, they are few) and the ranges copied into place (parallel).
class ConformingBuilder {
 public:
  ConformingBuilder(const HexMesh& mesh, ConformingMesh& out)
      : mesh_(mesh), f_(mesh.forest()), out_(out), corners_(mesh.num_nodes() + 64) {}

  void run(unsigned threads, std::size_t chunk) {
    threads = std::max(1u, threads);
    index_corners();
    const std::size_t nc = mesh_.num_cells();
    std::vector<std::uint8_t> transition(nc), contact(nc);
    const detail::ConformingInput in{mesh_, corners_, corner_level_, transition, contact};
    parallel_for(nc, threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t c = b; c < e; ++c) {
        // Every leaf across a face of c touches a corner of c (2:1 balance across faces): if
        // no corner sees another material or a dropped leaf, no face does.
        bool mixed = false;
        for (std::uint32_t v : mesh_.hex(c)) mixed |= corner_mixed_[v];
        transition[c] = detail::has_hanging_nodes(in, c);
        contact[c] = mixed ? detail::contact_faces(mesh_, c) : 0;
      }
    });
    // Several ranges per thread to even out the load; the result does not depend on them.
    if (!chunk) chunk = std::max<std::size_t>(256, nc / (8 * threads) + 1);
    std::vector<detail::ConformingPart> parts((nc + chunk - 1) / chunk);
    parallel_tasks(parts.size(), threads, [&](std::size_t i) {
      detail::convert_cells(in, i * chunk, std::min(nc, (i + 1) * chunk), parts[i]);
    });
    out_.materials_ = mesh_.materials();
    out_.box_ = f_.box();
    for (int a = 0; a < 3; ++a) out_.extent_[a] = f_.lattice_extent(a);
    number_new_nodes(parts);
    assemble(parts, threads);
  }

 private:
  // Every corner of every leaf, dropped ones included, so that the face rule sees the same
  // nodes from both sides even next to dropped cells. Kept corners are the hex mesh's nodes.
  // Per corner also the finest level of the leaves at it, and whether those leaves differ in
  // material or include a dropped one.
  void index_corners() {
    const auto& lat = mesh_.node_lattice();
    bool fresh;
    for (std::size_t v = 0; v < lat.size(); ++v) corners_.get(lat[v][0], lat[v][1], lat[v][2], std::uint32_t(v), fresh);
    corner_level_.assign(lat.size(), 0), corner_mixed_.assign(lat.size(), 0);
    std::vector<std::int32_t> material(lat.size());
    std::vector<std::uint8_t> seen(lat.size(), 0);
    auto visit = [&](std::uint32_t v, std::uint8_t level, bool dropped, std::int32_t m) {
      corner_level_[v] = std::max(corner_level_[v], level);
      if (dropped || (seen[v] && material[v] != m)) corner_mixed_[v] = 1;
      seen[v] = 1, material[v] = m;
    };
    std::uint32_t next = std::uint32_t(lat.size());
    for (std::size_t n = 0; n < f_.size(); ++n) {
      const Octant& o = f_[n];
      const std::uint32_t c = mesh_.leaf_cell()[n];
      if (c != HexMesh::kNoCell) {
        for (std::uint32_t v : mesh_.hex(c)) visit(v, o.level, false, mesh_.material()[c]);
        continue;
      }
      const std::uint32_t s = f_.edge(o.level);
      for (const auto& k : kHexCorner) {
        const std::uint32_t v = corners_.get(o.x + k[0] * s, o.y + k[1] * s, o.z + k[2] * s, next, fresh);
        if (fresh) {
          ++next;
          corner_level_.push_back(0), corner_mixed_.push_back(0), material.push_back(0), seen.push_back(0);
        }
        visit(v, o.level, true, 0);
      }
    }
  }

  // New nodes in order of first use over the cells: a part's points are in first-use order,
  // and a point shared with an earlier part (a face centre, a dropped leaf's corner) keeps the
  // number that part gave it.
  void number_new_nodes(std::vector<detail::ConformingPart>& parts) {
    const std::uint32_t original = std::uint32_t(mesh_.num_nodes());
    std::size_t shared = 0, total = 0;
    for (const auto& p : parts) {
      total += p.points.size();
      shared += p.points.size() - std::size_t(std::count(p.centre.begin(), p.centre.end(), 1));
    }
    reserve_huge(out_.nodes_, original + total), reserve_huge(out_.node_lattice_, original + total);
    out_.nodes_ = mesh_.nodes();
    out_.node_lattice_ = mesh_.node_lattice();
    out_.original_nodes_ = original;
    detail::NodeTable table(shared);
    local_to_global_.resize(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const auto& p = parts[i];
      auto& map = local_to_global_[i];
      map.resize(p.points.size());
      for (std::size_t k = 0; k < p.points.size(); ++k) {
        const auto& q = p.points[k];
        const std::uint32_t next = std::uint32_t(out_.nodes_.size());
        bool fresh = true;
        map[k] = p.centre[k] ? next : table.get(q[0], q[1], q[2], next, fresh);
        if (fresh) {
          out_.nodes_.push_back(f_.lattice_point(q[0], q[1], q[2]));
          out_.node_lattice_.push_back(q);
        }
      }
    }
    out_.stats_.added_nodes = out_.nodes_.size() - original;
  }

  // Copies the parts into the mesh at their prefix-sum positions, measuring the new elements'
  // quality on the way.
  void assemble(std::vector<detail::ConformingPart>& parts, unsigned threads) {
    const std::size_t np = parts.size();
    std::vector<std::size_t> elem_base(np + 1, 0), conn_base(np + 1, 0);
    for (std::size_t i = 0; i < np; ++i) {
      elem_base[i + 1] = elem_base[i] + parts[i].type.size();
      conn_base[i + 1] = conn_base[i] + parts[i].conn.size();
      out_.stats_.transition_cells += parts[i].transition_cells;
    }
    const std::size_t ne = elem_base[np];
    reserve_huge(out_.type_, ne), reserve_huge(out_.material_, ne), reserve_huge(out_.level_, ne);
    reserve_huge(out_.source_, ne), reserve_huge(out_.offset_, ne + 1), reserve_huge(out_.conn_, conn_base[np]);
    out_.type_.resize(ne), out_.material_.resize(ne), out_.level_.resize(ne), out_.source_.resize(ne);
    out_.offset_.assign(ne + 1, 0);
    out_.conn_.resize(conn_base[np]);
    struct Range {
      double lo = 1, hi = 1;
      bool any = false;
    };
    std::vector<Range> quality(np);
    const std::uint32_t original = std::uint32_t(mesh_.num_nodes());
    parallel_tasks(np, threads, [&](std::size_t i) {
      auto& p = parts[i];
      const auto& map = local_to_global_[i];
      const std::size_t e0 = elem_base[i];
      std::uint64_t at = conn_base[i];
      Range& q = quality[i];
      std::array<Vec3, 8> pts;
      for (std::size_t e = 0; e < p.type.size(); ++e) {
        const ElementType t = p.type[e];
        const std::uint32_t c = p.source[e];
        out_.type_[e0 + e] = t, out_.source_[e0 + e] = c;
        out_.material_[e0 + e] = mesh_.material()[c], out_.level_[e0 + e] = mesh_.level()[c];
        const int k = kElementNodes[int(t)];
        for (int j = 0; j < k; ++j) {
          const std::uint32_t v = p.conn[at - conn_base[i] + j];
          const std::uint32_t g = v < original ? v : map[v - original];
          out_.conn_[at + j] = g;
          pts[j] = out_.nodes_[g];
        }
        at += k;
        out_.offset_[e0 + e + 1] = at;
        if (t == ElementType::Hex8) continue;  // boxes: 1
        const double s = scaled_jacobian(t, std::span<const Vec3>(pts.data(), std::size_t(k)));
        if (!q.any) q.lo = q.hi = s, q.any = true;
        q.lo = std::min(q.lo, s), q.hi = std::max(q.hi, s);
      }
      std::vector<ElementType>().swap(p.type);
      std::vector<std::uint32_t>().swap(p.conn);
      std::vector<std::uint32_t>().swap(p.source);
    });
    for (std::size_t i = 0; i < np; ++i) {
      const auto shift = [&](std::vector<ElementSide>& to, const std::vector<ElementSide>& from) {
        for (ElementSide s : from) to.push_back({std::uint32_t(s.element + elem_base[i]), s.side});
      };
      for (int f = 0; f < 6; ++f) shift(out_.box_sides_[f], parts[i].box[f]);
      shift(out_.dropped_, parts[i].dropped);
      for (InterfaceSide s : parts[i].interfaces) {
        s.element = std::uint32_t(s.element + elem_base[i]);
        out_.interfaces_.push_back(s);
      }
    }
    auto key = [](const InterfaceSide& s) { return std::tuple(s.material, s.other, s.element, s.side); };
    std::sort(out_.interfaces_.begin(), out_.interfaces_.end(),
              [&](const InterfaceSide& x, const InterfaceSide& y) { return key(x) < key(y); });
    for (ElementType t : out_.type_) ++out_.stats_.count[int(t)];
    Range all;
    for (const Range& q : quality) {
      if (!q.any) continue;
      if (!all.any) all = q;
      all.lo = std::min(all.lo, q.lo), all.hi = std::max(all.hi, q.hi);
    }
    out_.stats_.min_scaled_jacobian = all.lo, out_.stats_.max_scaled_jacobian = all.hi;
  }

  const HexMesh& mesh_;
  const Forest& f_;
  ConformingMesh& out_;
  detail::NodeTable corners_;
  std::vector<std::uint8_t> corner_level_, corner_mixed_;  // per corner-table id
  std::vector<std::vector<std::uint32_t>> local_to_global_;  // per part: its points' node ids
};

ConformingMesh make_conforming(const HexMesh& mesh, unsigned threads, std::size_t cells_per_range) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  ConformingMesh out;
  ConformingBuilder(mesh, out).run(threads, cells_per_range);
  out.stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.stats_.cpu_seconds = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
  return out;
}

}  // namespace hulk
