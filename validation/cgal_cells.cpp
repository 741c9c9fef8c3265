// Voronoi cells from CGAL's 3D Delaunay triangulation, to cross-check
// vorocage.
//
//   cgal_cells FILE                 exact predicates, inexact constructions (EPICK)
//   cgal_cells --exact FILE         exact constructions (EPECK): exact volumes,
//                                   rounded once to double; the accuracy reference
//   cgal_cells --box L FILE         periodic cube [0, L)^3 (EPICK)
//
// A cell's volume is the sum over its Delaunay edges of the pyramids from the
// point over the polygon of circumcentres around the edge. A neighbour is an
// edge whose polygon has positive area: exactly non-zero with --exact, above
// 1e-12 of the squared edge length otherwise.
#include "common.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Periodic_3_Delaunay_triangulation_3.h>
#include <CGAL/Periodic_3_Delaunay_triangulation_traits_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <array>
#include <cstring>
#include <map>

template <class K>
std::vector<CellRow> free_cells(const std::vector<Xyz>& input, bool exact_zero, Clock& clock) {
    using Vb = CGAL::Triangulation_vertex_base_with_info_3<long, K>;
    using Tds = CGAL::Triangulation_data_structure_3<Vb>;
    using Dt = CGAL::Delaunay_triangulation_3<K, Tds>;
    using Point = typename K::Point_3;
    using Vector = typename K::Vector_3;
    using FT = typename K::FT;

    std::vector<std::pair<Point, long>> points;
    points.reserve(input.size());
    for (size_t i = 0; i < input.size(); ++i)
        points.emplace_back(Point(input[i].x, input[i].y, input[i].z), (long)i);
    Dt dt(points.begin(), points.end());
    clock.done("triangulate");
    require_distinct(dt.number_of_vertices(), input.size());

    std::vector<CellRow> cells(input.size());
    std::vector<typename Dt::Edge> edges;
    std::vector<typename Dt::Cell_handle> around;
    for (auto it = dt.finite_vertices_begin(); it != dt.finite_vertices_end(); ++it) {
        typename Dt::Vertex_handle v = it;
        CellRow& row = cells[v->info()];
        around.clear();
        dt.incident_cells(v, std::back_inserter(around));
        for (auto c : around) row.bounded = row.bounded && !dt.is_infinite(c);
        edges.clear();
        dt.finite_incident_edges(v, std::back_inserter(edges));
        FT volume = 0;
        const Point& p = v->point();
        for (const auto& e : edges) {
            auto w = e.first->vertex(e.second) == v ? e.first->vertex(e.third) : e.first->vertex(e.second);
            const Point& q = w->point();
            Point m = CGAL::midpoint(p, q);
            auto start = dt.incident_cells(e);
            auto c = start;
            bool infinite = false;
            std::vector<Point> ring;
            do {
                if (dt.is_infinite(c)) infinite = true;
                else ring.push_back(CGAL::circumcenter(c->vertex(0)->point(), c->vertex(1)->point(),
                                                     c->vertex(2)->point(), c->vertex(3)->point()));
            } while (++c != start);
            if (infinite) {
                row.neighbours.push_back(w->info());
                continue;
            }
            Vector area_vector(0, 0, 0);
            FT facet_volume = 0;
            for (size_t k = 0; k < ring.size(); ++k) {
                const Point& a = ring[k];
                const Point& b = ring[(k + 1) % ring.size()];
                area_vector = area_vector + CGAL::cross_product(a - m, b - m);
                facet_volume += CGAL::volume(p, m, a, b);
            }
            bool positive;
            if (exact_zero)
                positive = area_vector != CGAL::NULL_VECTOR;
            else
                positive = CGAL::to_double(area_vector.squared_length()) / 4 >
                           1e-24 * CGAL::to_double(CGAL::squared_distance(p, q)) *
                               CGAL::to_double(CGAL::squared_distance(p, q));
            if (positive) row.neighbours.push_back(w->info());
            volume += facet_volume < 0 ? -facet_volume : facet_volume;
        }
        // A lazy exact number's to_double comes from its interval, which can be
        // loose after a long chain of operations (slivers' far circumcentres).
        // Force the exact value when the interval is wider than 1e-12 relative
        // (not always: that is a hundred times slower), so every reference
        // volume is certified to 1e-12 and is in practice correctly rounded.
        auto interval = CGAL::to_interval(volume);
        if (interval.second - interval.first > 1e-12 * std::abs(interval.first))
            CGAL::exact(volume);
        row.volume = CGAL::to_double(volume);
    }
    clock.done("cells");
    return cells;
}

std::vector<CellRow> periodic_cells(const std::vector<Xyz>& input, double side, Clock& clock) {
    using K = CGAL::Exact_predicates_inexact_constructions_kernel;
    using Gt = CGAL::Periodic_3_Delaunay_triangulation_traits_3<K>;
    using Vb = CGAL::Triangulation_vertex_base_3<Gt, CGAL::Periodic_3_triangulation_ds_vertex_base_3<>>;
    using Vbi = CGAL::Triangulation_vertex_base_with_info_3<long, Gt, Vb>;
    using Cb = CGAL::Periodic_3_triangulation_ds_cell_base_3<>;
    using Cbb = CGAL::Triangulation_cell_base_3<Gt, Cb>;
    using Tds = CGAL::Triangulation_data_structure_3<Vbi, Cbb>;
    using P3dt = CGAL::Periodic_3_Delaunay_triangulation_3<Gt, Tds>;
    using Point = K::Point_3;

    // Bulk insertion takes bare points here; the info is set afterwards by
    // looking each vertex up by its coordinates.
    auto wrap = [side](double x) { return wrap_into(x, side); };
    std::vector<Point> points;
    std::map<std::array<double, 3>, long> index_of;
    for (size_t i = 0; i < input.size(); ++i) {
        std::array<double, 3> w{wrap(input[i].x), wrap(input[i].y), wrap(input[i].z)};
        points.emplace_back(w[0], w[1], w[2]);
        index_of.emplace(w, (long)i);
    }
    P3dt dt(P3dt::Iso_cuboid(0, 0, 0, side, side, side));
    dt.insert(points.begin(), points.end(), true);
    for (auto it = dt.vertices_begin(); it != dt.vertices_end(); ++it) {
        const Point& p = it->point();
        it->info() = index_of.at({p.x(), p.y(), p.z()});
    }
    if (!dt.is_1_cover()) dt.convert_to_1_sheeted_covering();
    if (!dt.is_1_cover()) {
        std::fprintf(stderr, "too few points for a 1-sheeted periodic triangulation\n");
        std::exit(3);
    }
    clock.done("triangulate");
    require_distinct(dt.number_of_vertices(), input.size());
    std::vector<CellRow> cells(input.size());
    std::vector<P3dt::Edge> edges;
    for (auto it = dt.vertices_begin(); it != dt.vertices_end(); ++it) {
        P3dt::Vertex_handle v = it;
        CellRow& row = cells[v->info()];
        row.volume = dt.dual_volume(v);
        edges.clear();
        dt.incident_edges(v, std::back_inserter(edges));
        for (const auto& e : edges) {
            auto w = e.first->vertex(e.second) == v ? e.first->vertex(e.third) : e.first->vertex(e.second);
            std::vector<Point> ring;
            dt.dual(e, std::back_inserter(ring));
            K::Vector_3 area_vector(0, 0, 0);
            for (size_t k = 0; k < ring.size(); ++k)
                area_vector = area_vector + CGAL::cross_product(ring[k] - ring[0], ring[(k + 1) % ring.size()] - ring[0]);
            auto seg = dt.construct_segment(dt.periodic_segment(e));
            double d2 = CGAL::to_double(seg.squared_length());
            if (area_vector.squared_length() / 4 > 1e-24 * d2 * d2) row.neighbours.push_back(w->info());
        }
    }
    clock.done("cells");
    return cells;
}

int main(int argc, char** argv) {
    bool exact = false;
    double side = 0;
    const char* file = nullptr;
    for (int k = 1; k < argc; ++k) {
        if (!std::strcmp(argv[k], "--exact")) exact = true;
        else if (!std::strcmp(argv[k], "--box") && k + 1 < argc) side = std::atof(argv[++k]);
        else file = argv[k];
    }
    if (!file) {
        std::fprintf(stderr, "usage: cgal_cells [--exact | --box L] FILE\n");
        return 2;
    }
    Clock clock;
    auto points = read_points(file);
    clock.done("read");
    std::vector<CellRow> cells;
    if (side > 0) cells = periodic_cells(points, side, clock);
    else if (exact) cells = free_cells<CGAL::Exact_predicates_exact_constructions_kernel>(points, true, clock);
    else cells = free_cells<CGAL::Exact_predicates_inexact_constructions_kernel>(points, false, clock);
    print_cells(cells);
    return 0;
}
