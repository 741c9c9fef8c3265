// Laguerre (power) cells from CGAL's 3D regular triangulation, to cross-check
// `vorocage voronoi --radii`.
//
//   cgal_laguerre FILE            exact predicates, inexact constructions (EPICK)
//   cgal_laguerre --exact FILE    exact constructions (EPECK): exact volumes,
//                                 rounded once to double; the reference
//   cgal_laguerre --box L FILE    periodic cube [0, L)^3: CGAL's periodic
//                                 regular triangulation (EPICK; weights below
//                                 1/64 of L^2, CGAL's own bound)
//
// FILE holds one sphere per line, x y z r ('#' comments); the weight is r^2.
// A cell's volume is the sum over its regular edges (p, q) of the pyramids
// from p over the polygon of weighted circumcentres around the edge, signed
// by the side of the radical plane p lies on (p can lie outside its own
// cell). A neighbour is an edge whose polygon has positive area: exactly
// non-zero with --exact, above 1e-12 of the squared edge length otherwise.
// Hidden spheres (empty power cells) are printed with volume 0 and no
// neighbours, as vorocage prints them.
#include "common.hpp"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Periodic_3_regular_triangulation_3.h>
#include <CGAL/Periodic_3_regular_triangulation_traits_3.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <cmath>
#include <cstring>
#include <map>

// x y z r
using Sphere = std::array<double, 4>;

template <class K>
std::vector<CellRow> laguerre_cells(const std::vector<Sphere>& input, bool exact_zero, Clock& clock) {
    using Vbb = CGAL::Regular_triangulation_vertex_base_3<K>;
    using Vb = CGAL::Triangulation_vertex_base_with_info_3<long, K, Vbb>;
    using Cb = CGAL::Regular_triangulation_cell_base_3<K>;
    using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
    using Rt = CGAL::Regular_triangulation_3<K, Tds>;
    using Bare = typename K::Point_3;
    using Point = typename K::Weighted_point_3;
    using Vector = typename K::Vector_3;
    using FT = typename K::FT;

    std::vector<std::pair<Point, long>> points;
    points.reserve(input.size());
    for (size_t i = 0; i < input.size(); ++i) {
        const Sphere& s = input[i];
        points.emplace_back(Point(Bare(s[0], s[1], s[2]), s[3] * s[3]), (long)i);
    }
    Rt rt(points.begin(), points.end());
    clock.done("triangulate");
    auto centre = [&rt](typename Rt::Cell_handle c) {
        return rt.geom_traits().construct_weighted_circumcenter_3_object()(
            c->vertex(0)->point(), c->vertex(1)->point(), c->vertex(2)->point(),
            c->vertex(3)->point());
    };

    std::vector<CellRow> cells(input.size());  // hidden: volume 0, no neighbours
    std::vector<typename Rt::Edge> edges;
    std::vector<typename Rt::Cell_handle> around;
    for (auto it = rt.finite_vertices_begin(); it != rt.finite_vertices_end(); ++it) {
        typename Rt::Vertex_handle v = it;
        CellRow& row = cells[v->info()];
        around.clear();
        rt.incident_cells(v, std::back_inserter(around));
        for (auto c : around) row.bounded = row.bounded && !rt.is_infinite(c);
        edges.clear();
        rt.finite_incident_edges(v, std::back_inserter(edges));
        FT volume = 0;
        const Bare p = v->point().point();
        const FT wp = v->point().weight();
        for (const auto& e : edges) {
            auto w = e.first->vertex(e.second) == v ? e.first->vertex(e.third) : e.first->vertex(e.second);
            const Bare q = w->point().point();
            const FT wq = w->point().weight();
            auto start = rt.incident_cells(e);
            auto c = start;
            bool infinite = false;
            std::vector<Bare> ring;
            do {
                if (rt.is_infinite(c)) infinite = true;
                else ring.push_back(centre(c));
            } while (++c != start);
            if (infinite) {
                row.neighbours.push_back(w->info());
                continue;
            }
            // Twice the vector area, turned to point from p to q.
            Vector d = q - p;
            Vector area(0, 0, 0);
            for (size_t k = 0; k < ring.size(); ++k)
                area = area + CGAL::cross_product(ring[k] - ring[0], ring[(k + 1) % ring.size()] - ring[0]);
            if (area * d < 0) area = -area;
            // The radical plane's point on the line p q.
            FT t = (d * d + wp - wq) / (2 * (d * d));
            Vector to_plane = t * d;
            volume += (area * to_plane) / 6;
            bool positive;
            if (exact_zero)
                positive = area != CGAL::NULL_VECTOR;
            else
                positive = CGAL::to_double(area.squared_length()) / 4 >
                           1e-24 * CGAL::to_double(d * d) * CGAL::to_double(d * d);
            if (positive) row.neighbours.push_back(w->info());
        }
        auto interval = CGAL::to_interval(volume);
        if (interval.second - interval.first > 1e-12 * std::abs(interval.first)) CGAL::exact(volume);
        row.volume = CGAL::to_double(volume);
    }
    clock.done("cells");
    return cells;
}

// Periodic power cells: CGAL's dual volumes; a neighbour is an edge whose
// dual polygon's area is above 1e-12 of the squared edge length. Hidden
// spheres are no vertices and keep volume 0 and no neighbours.
std::vector<CellRow> periodic_cells(const std::vector<Sphere>& input, double side, Clock& clock) {
    using K = CGAL::Exact_predicates_inexact_constructions_kernel;
    using Gt = CGAL::Periodic_3_regular_triangulation_traits_3<K>;
    using Vb = CGAL::Regular_triangulation_vertex_base_3<Gt, CGAL::Periodic_3_triangulation_ds_vertex_base_3<>>;
    using Vbi = CGAL::Triangulation_vertex_base_with_info_3<long, Gt, Vb>;
    using Cb = CGAL::Regular_triangulation_cell_base_3<Gt, CGAL::Periodic_3_triangulation_ds_cell_base_3<>>;
    using Tds = CGAL::Triangulation_data_structure_3<Vbi, Cb>;
    using P3rt = CGAL::Periodic_3_regular_triangulation_3<Gt, Tds>;
    using Bare = K::Point_3;
    using Point = Gt::Weighted_point_3;

    auto wrap = [side](double x) { return wrap_into(x, side); };
    std::vector<Point> points;
    std::map<std::array<double, 3>, long> index_of;
    for (size_t i = 0; i < input.size(); ++i) {
        const Sphere& s = input[i];
        std::array<double, 3> w{wrap(s[0]), wrap(s[1]), wrap(s[2])};
        points.emplace_back(Bare(w[0], w[1], w[2]), s[3] * s[3]);
        index_of.emplace(w, (long)i);
    }
    P3rt rt(P3rt::Iso_cuboid(0, 0, 0, side, side, side));
    rt.insert(points.begin(), points.end(), true);
    if (!rt.is_1_cover()) {
        std::fprintf(stderr, "too few spheres for a 1-sheeted periodic regular triangulation\n");
        std::exit(3);
    }
    clock.done("triangulate");
    std::vector<CellRow> cells(input.size());
    std::vector<P3rt::Edge> edges;
    for (auto it = rt.vertices_begin(); it != rt.vertices_end(); ++it) {
        P3rt::Vertex_handle v = it;
        const Bare& p = v->point().point();
        long i = index_of.at({p.x(), p.y(), p.z()});
        CellRow& row = cells[i];
        row.volume = rt.dual_volume(v);
        edges.clear();
        rt.incident_edges(v, std::back_inserter(edges));
        for (const auto& e : edges) {
            auto w = e.first->vertex(e.second) == v ? e.first->vertex(e.third) : e.first->vertex(e.second);
            const Bare& q = w->point().point();
            std::vector<Bare> ring;
            rt.dual(e, std::back_inserter(ring));
            K::Vector_3 area(0, 0, 0);
            for (size_t k = 0; k < ring.size(); ++k)
                area = area + CGAL::cross_product(ring[k] - ring[0], ring[(k + 1) % ring.size()] - ring[0]);
            auto seg = rt.construct_segment(rt.periodic_segment(e));
            double d2 = CGAL::to_double(seg.squared_length());
            if (area.squared_length() / 4 > 1e-24 * d2 * d2) row.neighbours.push_back(index_of.at({q.x(), q.y(), q.z()}));
        }
    }
    clock.done("cells");
    return cells;
}

int main(int argc, char** argv) {
    bool exact = false;
    double side = 0;
    const char* file = nullptr;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--exact") == 0) exact = true;
        else if (std::strcmp(argv[i], "--box") == 0 && i + 1 < argc) side = std::atof(argv[++i]);
        else file = argv[i];
    }
    if (!file) {
        std::fprintf(stderr, "usage: cgal_laguerre [--exact | --box L] FILE\n");
        return 2;
    }
    auto spheres = read_rows<4>(file, "x y z r");
    Clock clock;
    auto cells = side > 0 ? periodic_cells(spheres, side, clock)
                 : exact  ? laguerre_cells<CGAL::Exact_predicates_exact_constructions_kernel>(spheres, true, clock)
                          : laguerre_cells<CGAL::Exact_predicates_inexact_constructions_kernel>(spheres, false, clock);
    print_cells(cells);
    clock.done("write");
    return 0;
}
