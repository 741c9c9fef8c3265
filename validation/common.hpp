// Shared by the validation programs: reading vorocage point files, timing,
// and printing cells in the columns `vorocage verify` reads:
//   index volume count neighbour...   (volume "inf" when unbounded)
#pragma once
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

struct Xyz {
    double x, y, z;
};

struct CellRow {
    bool bounded = true;
    double volume = 0.0;
    std::vector<long> neighbours;
};

// One row of N numbers per line, '#' comments, blank lines skipped; exits 2
// on bad input, saying `expected` (what a row holds).
template <size_t N>
std::vector<std::array<double, N>> read_rows(const char* path, const char* expected) {
    std::ifstream in(path);
    if (!in) {
        std::fprintf(stderr, "%s: cannot read\n", path);
        std::exit(2);
    }
    std::vector<std::array<double, N>> rows;
    std::string line;
    long number = 0;
    while (std::getline(in, line)) {
        ++number;
        std::istringstream words(line.substr(0, line.find('#')));
        std::array<double, N> row;
        if (!(words >> row[0])) continue;
        for (size_t k = 1; k < N; ++k) {
            if (!(words >> row[k])) {
                std::fprintf(stderr, "%s:%ld: expected %s\n", path, number, expected);
                std::exit(2);
            }
        }
        rows.push_back(row);
    }
    return rows;
}

// One point per line.
inline std::vector<Xyz> read_points(const char* path) {
    std::vector<Xyz> points;
    for (const auto& r : read_rows<3>(path, "3 coordinates")) points.push_back({r[0], r[1], r[2]});
    return points;
}

// x wrapped into [0, side) (a tiny negative x would round to side).
inline double wrap_into(double x, double side) {
    double w = std::fmod(x, side);
    if (w < 0) w += side;
    return w >= side ? 0.0 : w;
}

// Exits 3 when the triangulation merged duplicate points.
inline void require_distinct(size_t vertices, size_t points) {
    if (vertices != points) {
        std::fprintf(stderr, "duplicate points: %zu of %zu are distinct\n", vertices, points);
        std::exit(3);
    }
}

inline void print_cells(const std::vector<CellRow>& cells) {
    std::printf("# index volume count neighbours\n");
    for (size_t i = 0; i < cells.size(); ++i) {
        const CellRow& c = cells[i];
        if (c.bounded)
            std::printf("%zu %.17e %zu", i, c.volume, c.neighbours.size());
        else
            std::printf("%zu inf %zu", i, c.neighbours.size());
        for (long n : c.neighbours) std::printf(" %ld", n);
        std::printf("\n");
    }
}

class Clock {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

public:
    void done(const char* phase) {
        auto now = std::chrono::steady_clock::now();
        std::fprintf(stderr, "timing %s: %.3f s\n", phase,
                     std::chrono::duration<double>(now - start).count());
        start = now;
    }
};
