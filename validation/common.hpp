// Shared by the validation programs: reading vorocage point files, timing,
// and printing cells in the columns `vorocage verify` reads:
//   index volume count neighbour...   (volume "inf" when unbounded)
#pragma once
#include <chrono>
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

// One point per line, '#' comments, blank lines skipped; exits 2 on bad input.
inline std::vector<Xyz> read_points(const char* path) {
    std::ifstream in(path);
    if (!in) {
        std::fprintf(stderr, "%s: cannot read\n", path);
        std::exit(2);
    }
    std::vector<Xyz> points;
    std::string line;
    long number = 0;
    while (std::getline(in, line)) {
        ++number;
        std::string content = line.substr(0, line.find('#'));
        std::istringstream words(content);
        Xyz p;
        if (!(words >> p.x)) continue;
        if (!(words >> p.y >> p.z)) {
            std::fprintf(stderr, "%s:%ld: expected 3 coordinates\n", path, number);
            std::exit(2);
        }
        points.push_back(p);
    }
    return points;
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
