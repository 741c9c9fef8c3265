// Voronoi cells from voro++, to cross-check vorocage.
//
//   voro_cells FILE            non-periodic: a container padded well beyond the
//                              points; a cell that reaches a wall is unbounded
//   voro_cells --clip FILE     non-periodic, voro++'s usual set-up: the
//                              container is the points' bounding box and hull
//                              cells are cut by its walls (for timings; the
//                              hull cells differ from the unbounded true ones)
//   voro_cells --box L FILE    periodic cube [0, L)^3
//
// A neighbour is a face of area above 1e-12 of the cell's volume^(2/3).
// voro++ decides with absolute tolerances (about 1e-11 on squared lengths), so
// compare at a typical spacing near 1.
#include "common.hpp"

#include <voro++/voro++.hh>
#include <cmath>
#include <cstring>

using namespace voro;

template <class Container>
std::vector<CellRow> cells_of(Container& con, size_t n, Clock& clock) {
    std::vector<CellRow> cells(n);
    c_loop_all loop(con);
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

int main(int argc, char** argv) {
    double side = 0;
    bool clip = false;
    const char* file = nullptr;
    for (int k = 1; k < argc; ++k) {
        if (!std::strcmp(argv[k], "--box") && k + 1 < argc) side = std::atof(argv[++k]);
        else if (!std::strcmp(argv[k], "--clip")) clip = true;
        else file = argv[k];
    }
    if (!file) {
        std::fprintf(stderr, "usage: voro_cells [--box L | --clip] FILE\n");
        return 2;
    }
    Clock clock;
    auto points = read_points(file);
    clock.done("read");
    size_t n = points.size();
    // About five points per block, as voro++ recommends.
    std::vector<CellRow> cells;
    if (side > 0) {
        int blocks = std::max(1, (int)std::cbrt(n / 5.0));
        container con(0, side, 0, side, 0, side, blocks, blocks, blocks, true, true, true, 8);
        for (size_t i = 0; i < n; ++i) {
            auto wrap = [side](double x) { double w = std::fmod(x, side); return w < 0 ? w + side : w; };
            con.put((int)i, wrap(points[i].x), wrap(points[i].y), wrap(points[i].z));
        }
        clock.done("insert");
        cells = cells_of(con, n, clock);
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
        container con(lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad, lo[2] - pad, hi[2] + pad,
                      blocks, blocks, blocks, false, false, false, 8);
        for (size_t i = 0; i < n; ++i) con.put((int)i, points[i].x, points[i].y, points[i].z);
        clock.done("insert");
        cells = cells_of(con, n, clock);
    }
    print_cells(cells);
    return 0;
}
