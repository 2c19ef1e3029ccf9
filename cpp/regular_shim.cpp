// A small C interface to CGAL's sequential Regular_triangulation_3 (exact predicates,
// inexact constructions), for twophase. Written for this project against CGAL's public API.
//
// Points are inserted one by one, in the order given, with no spatial sort, so the
// triangulation data structure (cell storage order and vertex order inside a cell) is the one
// Yade's one-by-one insertion produces for the same sequence. No C++ exception crosses this
// interface: every entry point catches and reports through an error buffer.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/version.h>

#include <cstdint>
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

typedef CGAL::Triangulation_vertex_base_with_info_3<VertexInfo, K, Vb0> Vb;
typedef CGAL::Regular_triangulation_cell_base_3<K> Cb0;
typedef CGAL::Triangulation_cell_base_with_info_3<int64_t, K, Cb0> Cb;
typedef CGAL::Triangulation_data_structure_3<Vb, Cb> Tds;
typedef CGAL::Regular_triangulation_3<K, Tds> Rt;
typedef K::Point_3 Point;
typedef K::Weighted_point_3 WPoint;

struct Result {
    int dimension = -1;
    std::vector<uint32_t> cells;      // 4 vertex ids per finite cell, CGAL storage order
    std::vector<int64_t> neighbors;   // 4 cell indices per finite cell, -1 = infinite cell
    std::vector<uint32_t> vertex_ids; // ids of the finite vertices at the end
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
// ids: n vertex ids). Returns an opaque handle, or null with a message in err.
void* tp_rt_build(size_t n, const double* xyz, const double* w, const uint32_t* ids, char* err,
                  size_t err_len) {
    try {
        Rt rt;
        for (size_t i = 0; i < n; ++i) {
            WPoint p(Point(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]), w[i]);
            Rt::Vertex_handle vh = rt.insert(p);
            if (vh == Rt::Vertex_handle()) continue;  // hidden at insertion
            // An existing vertex returned for a repeated point keeps its id: the new point is
            // the hidden one.
            if (vh->info().id == NO_ID) vh->info().id = ids[i];
        }
        Result* r = new Result();
        r->dimension = rt.dimension();
        int64_t k = 0;
        for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c) c->info() = k++;
        r->cells.reserve(4 * (size_t)k);
        r->neighbors.reserve(4 * (size_t)k);
        for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c) {
            for (int j = 0; j < 4; ++j) r->cells.push_back(c->vertex(j)->info().id);
            for (int j = 0; j < 4; ++j) {
                Rt::Cell_handle nb = c->neighbor(j);
                r->neighbors.push_back(rt.is_infinite(nb) ? -1 : nb->info());
            }
        }
        r->vertex_ids.reserve(rt.number_of_vertices());
        for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v)
            r->vertex_ids.push_back(v->info().id);
        return r;
    } catch (const std::exception& e) {
        set_error(err, err_len, e.what());
    } catch (...) {
        set_error(err, err_len, "unknown C++ exception in CGAL");
    }
    return nullptr;
}

int tp_rt_dimension(const void* h) { return static_cast<const Result*>(h)->dimension; }
size_t tp_rt_num_cells(const void* h) { return static_cast<const Result*>(h)->cells.size() / 4; }
size_t tp_rt_num_vertices(const void* h) {
    return static_cast<const Result*>(h)->vertex_ids.size();
}

void tp_rt_copy(const void* h, uint32_t* cells, int64_t* neighbors, uint32_t* vertex_ids) {
    const Result* r = static_cast<const Result*>(h);
    std::memcpy(cells, r->cells.data(), r->cells.size() * sizeof(uint32_t));
    std::memcpy(neighbors, r->neighbors.data(), r->neighbors.size() * sizeof(int64_t));
    std::memcpy(vertex_ids, r->vertex_ids.data(), r->vertex_ids.size() * sizeof(uint32_t));
}

void tp_rt_free(void* h) { delete static_cast<Result*>(h); }

}  // extern "C"
