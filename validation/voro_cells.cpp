// Voronoi cells from voro++, to cross-check vorocage.
//
//   voro_cells FILE            non-periodic: a container padded well beyond the
//                              points; a cell that reaches a wall is unbounded
//   voro_cells --clip FILE     non-periodic, voro++'s usual set-up: the
//                              container is the points' bounding box and hull
//                              cells are cut by its walls (for timings; the
//                              hull cells differ from the unbounded true ones)
//   voro_cells --box L FILE    periodic cube [0, L)^3
//   voro_cells --cell LX LY LZ XY XZ YZ FILE
//                              periodic triclinic box spanned by (LX, 0, 0),
//                              (XY, LY, 0), (XZ, YZ, LZ): container_periodic
//   voro_cells --radii ...     radical (Laguerre) cells of x y z r rows, with
//                              container_poly; a sphere voro++ gives no cell
//                              (hidden) is printed as vorocage prints it:
//                              volume 0, no neighbours
//
// A neighbour is a face of area above 1e-12 of the cell's volume^(2/3).
// voro++ decides with absolute tolerances (about 1e-11 on squared lengths), so
// compare at a typical spacing near 1.
#include "common.hpp"

#include <voro++/voro++.hh>
#include <cmath>
#include <cstring>

using namespace voro;

template <class Container, class Loop = c_loop_all>
std::vector<CellRow> cells_of(Container& con, size_t n, Clock& clock) {
    // Rows of spheres left without a cell keep volume 0 and no neighbours.
    std::vector<CellRow> cells(n);
    Loop loop(con);
    voronoicell_neighbor cell;
    std::vector<int> neighbours;
    std::vector<double> areas;
    if (loop.start()) do {
        if (!con.compute_cell(cell, loop)) continue;
        CellRow& row = cells[loop.pid()];
        row.volume = cell.volume();
        cell.neighbors(neighbours);
        cell.face_areas(areas);
        double small = 1e-12 * std::pow(row.volume, 2.0 / 3.0);
        for (size_t k = 0; k < neighbours.size(); ++k) {
            if (neighbours[k] < 0) row.bounded = false;
            else if (areas[k] > small) row.neighbours.push_back(neighbours[k]);
        }
    } while (loop.inc());
    clock.done("cells");
    return cells;
}

// The cells of `points` (with `radii`, if not empty) in a container over
// [lo, hi) of `blocks` per side, periodic or not.
std::vector<CellRow> cells_in(const std::vector<Xyz>& points, const std::vector<double>& radii,
                              const double lo[3], const double hi[3], int blocks, bool periodic,
                              Clock& clock) {
    size_t n = points.size();
    auto place = [&](size_t i, int k) {
        double x = k == 0 ? points[i].x : k == 1 ? points[i].y : points[i].z;
        if (!periodic) return x;
        return lo[k] + wrap_into(x - lo[k], hi[k] - lo[k]);
    };
    if (radii.empty()) {
        container con(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2], blocks, blocks, blocks, periodic,
                      periodic, periodic, 8);
        for (size_t i = 0; i < n; ++i) con.put((int)i, place(i, 0), place(i, 1), place(i, 2));
        clock.done("insert");
        return cells_of(con, n, clock);
    }
    container_poly con(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2], blocks, blocks, blocks, periodic,
                       periodic, periodic, 8);
    for (size_t i = 0; i < n; ++i) con.put((int)i, place(i, 0), place(i, 1), place(i, 2), radii[i]);
    clock.done("insert");
    return cells_of(con, n, clock);
}

// The cells of `points` (with `radii`, if not empty) in the periodic
// triclinic box `box` = LX LY LZ XY XZ YZ.
std::vector<CellRow> triclinic_cells(const std::vector<Xyz>& points, const std::vector<double>& radii,
                                     const double box[6], Clock& clock) {
    size_t n = points.size();
    int blocks = std::max(1, (int)std::cbrt(n / 5.0));
    if (radii.empty()) {
        container_periodic con(box[0], box[3], box[1], box[4], box[5], box[2], blocks, blocks, blocks, 8);
        for (size_t i = 0; i < n; ++i) con.put((int)i, points[i].x, points[i].y, points[i].z);
        clock.done("insert");
        return cells_of<container_periodic, c_loop_all_periodic>(con, n, clock);
    }
    container_periodic_poly con(box[0], box[3], box[1], box[4], box[5], box[2], blocks, blocks, blocks, 8);
    for (size_t i = 0; i < n; ++i) con.put((int)i, points[i].x, points[i].y, points[i].z, radii[i]);
    clock.done("insert");
    return cells_of<container_periodic_poly, c_loop_all_periodic>(con, n, clock);
}

int main(int argc, char** argv) {
    double side = 0, box[6] = {0, 0, 0, 0, 0, 0};
    bool clip = false, with_radii = false, tilted = false;
    const char* file = nullptr;
    for (int k = 1; k < argc; ++k) {
        if (!std::strcmp(argv[k], "--box") && k + 1 < argc) side = std::atof(argv[++k]);
        else if (!std::strcmp(argv[k], "--cell") && k + 6 < argc) {
            for (double& b : box) b = std::atof(argv[++k]);
            tilted = true;
        }
        else if (!std::strcmp(argv[k], "--clip")) clip = true;
        else if (!std::strcmp(argv[k], "--radii")) with_radii = true;
        else file = argv[k];
    }
    if (!file) {
        std::fprintf(stderr, "usage: voro_cells [--box L | --cell LX LY LZ XY XZ YZ | --clip] [--radii] FILE\n");
        return 2;
    }
    Clock clock;
    std::vector<Xyz> points;
    std::vector<double> radii;
    if (with_radii) {
        for (const auto& r : read_rows<4>(file, "x y z r")) {
            points.push_back({r[0], r[1], r[2]});
            radii.push_back(r[3]);
        }
    } else {
        points = read_points(file);
    }
    clock.done("read");
    size_t n = points.size();
    // About five points per block, as voro++ recommends.
    std::vector<CellRow> cells;
    if (tilted) {
        cells = triclinic_cells(points, radii, box, clock);
    } else if (side > 0) {
        int blocks = std::max(1, (int)std::cbrt(n / 5.0));
        const double lo[3] = {0, 0, 0}, hi[3] = {side, side, side};
        cells = cells_in(points, radii, lo, hi, blocks, true, clock);
    } else {
        double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
        for (const Xyz& p : points) {
            const double c[3] = {p.x, p.y, p.z};
            for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c[k]), hi[k] = std::max(hi[k], c[k]);
        }
        double extent = std::max(hi[0] - lo[0], std::max(hi[1] - lo[1], hi[2] - lo[2]));
        // Padded, hull cells reach the walls and interior ones do not.
        double pad = clip ? 0.0 : extent;
        int spread = clip ? 1 : 3;
        int blocks = spread * std::max(1, (int)std::cbrt(n / 5.0));
        const double from[3] = {lo[0] - pad, lo[1] - pad, lo[2] - pad};
        const double to[3] = {hi[0] + pad, hi[1] + pad, hi[2] + pad};
        cells = cells_in(points, radii, from, to, blocks, false, clock);
    }
    print_cells(cells);
    return 0;
}
