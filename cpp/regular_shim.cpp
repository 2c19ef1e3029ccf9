// A small C interface to CGAL's sequential Regular_triangulation_3 (exact predicates,
// inexact constructions), for twophase. Written for this project against CGAL's public API.
//
// Points are inserted one by one, in the order given, with no spatial sort, so the
// triangulation data structure (cell storage order and vertex order inside a cell) is the one
// Yade's one-by-one insertion produces for the same sequence. No C++ exception crosses this
// interface: every entry point catches and reports through an error buffer.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Hidden_point_memory_policy.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/version.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <vector>

namespace {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Regular_triangulation_vertex_base_3<K> Vb0;
const uint32_t NO_ID = std::numeric_limits<uint32_t>::max();

// Vertex info with a default that marks a vertex no point has claimed yet.
struct VertexInfo {
    uint32_t id = NO_ID;
};

// The hidden-point store of a cell when hidden points are discarded. CGAL keeps a hidden point
// only to re-insert it if a vertex is removed, and we never remove one (a hidden point stays
// hidden as points are added), so nothing is stored and a cell is smaller than with std::list;
// with Discard_hidden_points CGAL only asks for the end of an empty range. This does not change
// the triangulation: keeping them costs re-locating each hidden point of every cell an
// insertion destroys, and a point location reads the triangulation without changing it.
struct NoHiddenPoints {
    typedef const K::Weighted_point_3* iterator;
    typedef const K::Weighted_point_3* const_iterator;
    iterator end() const { return nullptr; }
};

typedef CGAL::Triangulation_vertex_base_with_info_3<VertexInfo, K, Vb0> Vb;
typedef CGAL::Triangulation_cell_base_3<K> Cb00;
typedef CGAL::Regular_triangulation_cell_base_3<K, Cb00, CGAL::Discard_hidden_points, NoHiddenPoints>
    Cb0;
typedef CGAL::Triangulation_cell_base_with_info_3<uint32_t, K, Cb0> Cb;
typedef CGAL::Triangulation_data_structure_3<Vb, Cb> Tds;
typedef CGAL::Regular_triangulation_3<K, Tds> Rt;
typedef K::Point_3 Point;
typedef K::Weighted_point_3 WPoint;

// A triangulation being handed to Rust: made by tp_rt_build, read by tp_rt_fill, freed by
// tp_rt_free.
struct Handle {
    Rt rt;
    size_t n_finite_cells = 0;
    size_t n_vertices = 0;
    double build_s = 0;
};

// A uniform grid of the vertices inserted so far, to start each point location next to the new
// point instead of at the hull. The located cell — the one containing the point — does not
// depend on where the walk starts (for a point inside a cell), and the conflict zone and the new
// cells follow from it alone, so the triangulation data structure (cell and vertex order) is
// the same as with CGAL's default start; only the walk is shorter. Points far outside the grid
// (Yade's six wall spheres, far outside the packing) use the default start.
class HintGrid {
  public:
    // `box` (lo x, y, z, hi x, y, z) is where the points are dense (the packing); points
    // outside it get no hint. Null: no grid at all.
    HintGrid(size_t n, const double* xyz, const double* box) {
        if (box == nullptr || n == 0) return;
        double vol = 1;
        for (int a = 0; a < 3; ++a) vol *= std::max(box[3 + a] - box[a], 1e-300);
        double h = std::cbrt(vol / (double)n);  // about one point per grid cell
        for (int a = 0; a < 3; ++a) {
            double len = std::max(box[3 + a] - box[a], 1e-300);
            origin_[a] = box[a];
            dims_[a] = std::max<size_t>(1, std::min<size_t>(1024, (size_t)(len / h) + 1));
            inv_h_[a] = dims_[a] / len;
        }
        slots_.assign(dims_[0] * dims_[1] * dims_[2], Rt::Vertex_handle());
        cell_of_.assign(n, SIZE_MAX);
        for (size_t i = 0; i < n; ++i) cell_of_[i] = index(xyz + 3 * i);
    }

    // A live vertex near point i (in its grid cell or the 26 around it), or none.
    Rt::Vertex_handle hint(const Rt& rt, size_t i) const {
        size_t c = cell_of_.empty() ? SIZE_MAX : cell_of_[i];
        if (c == SIZE_MAX) return Rt::Vertex_handle();
        size_t ix = c % dims_[0], iy = (c / dims_[0]) % dims_[1], iz = c / (dims_[0] * dims_[1]);
        for (int ring = 0; ring <= 1; ++ring) {
            for (long dz = -ring; dz <= ring; ++dz)
                for (long dy = -ring; dy <= ring; ++dy)
                    for (long dx = -ring; dx <= ring; ++dx) {
                        long x = (long)ix + dx, y = (long)iy + dy, z = (long)iz + dz;
                        if (x < 0 || y < 0 || z < 0 || x >= (long)dims_[0] || y >= (long)dims_[1] ||
                            z >= (long)dims_[2])
                            continue;
                        Rt::Vertex_handle v = slots_[(size_t)x + dims_[0] * ((size_t)y + dims_[1] * (size_t)z)];
                        // A vertex hidden by a later insertion is freed; its slot in CGAL's
                        // compact container stays allocated, so the check is safe, and a slot
                        // reused by a newer vertex is still a valid start.
                        if (v != Rt::Vertex_handle() && rt.tds().vertices().is_used(v)) return v;
                    }
        }
        return Rt::Vertex_handle();
    }

    void record(size_t i, Rt::Vertex_handle v) {
        if (!cell_of_.empty() && cell_of_[i] != SIZE_MAX) slots_[cell_of_[i]] = v;
    }

  private:
    size_t index(const double* p) const {
        size_t k[3];
        for (int a = 0; a < 3; ++a) {
            double t = (p[a] - origin_[a]) * inv_h_[a];
            if (!(t >= 0) || t >= (double)dims_[a] + 1) return SIZE_MAX;
            k[a] = std::min(dims_[a] - 1, (size_t)t);
        }
        return k[0] + dims_[0] * (k[1] + dims_[1] * k[2]);
    }

    double origin_[3] = {0, 0, 0}, inv_h_[3] = {1, 1, 1};
    size_t dims_[3] = {1, 1, 1};
    std::vector<Rt::Vertex_handle> slots_;
    std::vector<size_t> cell_of_;
};

void set_error(char* buf, size_t len, const char* msg) {
    if (buf == nullptr || len == 0) return;
    std::strncpy(buf, msg, len - 1);
    buf[len - 1] = '\0';
}

}  // namespace

extern "C" {

const char* tp_cgal_version() { return CGAL_VERSION_STR; }

// Builds the regular triangulation of n weighted points (xyz: 3n coordinates, w: n weights,
// ids: n vertex ids; box: 6 numbers, the region where a grid of the inserted vertices speeds up
// point location, or null) and numbers its finite cells. Returns an opaque handle, or null
// with a message in err.
void* tp_rt_build(size_t n, const double* xyz, const double* w, const uint32_t* ids,
                  const double* box, char* err, size_t err_len) {
    try {
        auto t0 = std::chrono::steady_clock::now();
        std::unique_ptr<Handle> h(new Handle());
        Rt& rt = h->rt;
        {
            HintGrid grid(n, xyz, box);
            for (size_t i = 0; i < n; ++i) {
                WPoint p(Point(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]), w[i]);
                Rt::Vertex_handle vh = rt.insert(p, grid.hint(rt, i));
                if (vh == Rt::Vertex_handle()) continue;  // hidden at insertion
                // An existing vertex returned for a repeated point keeps its id: the new point
                // is the hidden one.
                if (vh->info().id == NO_ID) vh->info().id = ids[i];
                grid.record(i, vh);
            }
        }
        // Number the finite cells in storage order (the order of finite_cells_begin) and mark
        // the infinite ones, so a neighbour's index is one read of its info.
        uint32_t k = 0;
        for (auto c = rt.tds().cells().begin(); c != rt.tds().cells().end(); ++c) {
            if (rt.is_infinite(c)) {
                c->info() = NO_ID;
            } else {
                if (k == NO_ID) throw std::length_error("more than 2^32 - 2 finite cells");
                c->info() = k++;
            }
        }
        h->n_finite_cells = k;
        h->n_vertices = rt.number_of_vertices();
        h->build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return h.release();
    } catch (const std::exception& e) {
        set_error(err, err_len, e.what());
    } catch (...) {
        set_error(err, err_len, "unknown C++ exception in CGAL");
    }
    return nullptr;
}

int tp_rt_dimension(const void* h) { return static_cast<const Handle*>(h)->rt.dimension(); }
size_t tp_rt_num_cells(const void* h) { return static_cast<const Handle*>(h)->n_finite_cells; }
size_t tp_rt_num_vertices(const void* h) { return static_cast<const Handle*>(h)->n_vertices; }
double tp_rt_build_seconds(const void* h) { return static_cast<const Handle*>(h)->build_s; }

// Writes the 4 vertex ids and the 4 neighbour indices (NO_ID: infinite) of every finite cell
// in storage order, and the ids of the finite vertices. A cell's neighbours and vertices lie
// anywhere in memory, so they are prefetched a few cells ahead of their use.
void tp_rt_fill(const void* hv, uint32_t* cells, uint32_t* neighbors, uint32_t* vertex_ids) {
    const Rt& rt = static_cast<const Handle*>(hv)->rt;
    const int AHEAD = 12;
    auto ahead = rt.finite_cells_begin();
    for (int a = 0; a < AHEAD && ahead != rt.finite_cells_end(); ++a) ++ahead;
    size_t k = 0;
    for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c, ++k) {
        if (ahead != rt.finite_cells_end()) {
            for (int j = 0; j < 4; ++j) {
                __builtin_prefetch(&*ahead->neighbor(j));
                __builtin_prefetch(&*ahead->vertex(j));
            }
            ++ahead;
        }
        for (int j = 0; j < 4; ++j) {
            cells[4 * k + j] = c->vertex(j)->info().id;
            neighbors[4 * k + j] = c->neighbor(j)->info();
        }
    }
    size_t v = 0;
    for (auto it = rt.finite_vertices_begin(); it != rt.finite_vertices_end(); ++it)
        vertex_ids[v++] = it->info().id;
}

void tp_rt_free(void* h) { delete static_cast<Handle*>(h); }

}  // extern "C"
