// Writes a displaced sphere of about N triangles as OBJ (vertices and faces only), the
// shape of a scanned or simulated mesh: bench/load.sh makes its big inputs with it, so
// that the repository holds no large files.
//   displaced_sphere TRIANGLES OUT.obj
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: displaced_sphere TRIANGLES OUT.obj\n");
    return 2;
  }
  const double triangles = std::atof(argv[1]);
  // rings x (2 rings) segments: 4 rings (rings - 1) triangles.
  const long rings = std::max(3L, std::lround(std::sqrt(triangles / 4)));
  const long segments = 2 * rings;
  FILE* out = std::fopen(argv[2], "w");
  if (!out) {
    std::perror(argv[2]);
    return 2;
  }
  std::vector<char> buffer(1 << 20);
  std::setvbuf(out, buffer.data(), _IOFBF, buffer.size());
  const double pi = 3.14159265358979323846;
  auto radius = [](double theta, double phi) {
    return 1.0 + 0.04 * std::sin(9 * theta) * std::sin(7 * phi) +
           0.01 * std::sin(41 * theta + 3 * phi);
  };
  std::fprintf(out, "# displaced sphere, %ld rings x %ld segments\n", rings, segments);
  std::fprintf(out, "v 0 %.6f 0\n", radius(0, 0));
  for (long i = 1; i < rings; ++i) {
    const double theta = pi * static_cast<double>(i) / static_cast<double>(rings);
    for (long j = 0; j < segments; ++j) {
      const double phi = 2 * pi * static_cast<double>(j) / static_cast<double>(segments);
      const double r = radius(theta, phi);
      std::fprintf(out, "v %.6f %.6f %.6f\n", r * std::sin(theta) * std::cos(phi),
                   r * std::cos(theta), r * std::sin(theta) * std::sin(phi));
    }
  }
  std::fprintf(out, "v 0 %.6f 0\n", -radius(pi, 0));
  auto ring_vertex = [&](long i, long j) {
    return 2 + (i - 1) * segments + (j % segments);
  };  // 1-based
  const long south = 2 + (rings - 1) * segments;
  for (long j = 0; j < segments; ++j)
    std::fprintf(out, "f 1 %ld %ld\n", ring_vertex(1, j + 1), ring_vertex(1, j));
  for (long i = 1; i + 1 < rings; ++i)
    for (long j = 0; j < segments; ++j) {
      const long a = ring_vertex(i, j), b = ring_vertex(i, j + 1), c = ring_vertex(i + 1, j + 1),
                 d = ring_vertex(i + 1, j);
      std::fprintf(out, "f %ld %ld %ld\nf %ld %ld %ld\n", a, b, c, a, c, d);
    }
  for (long j = 0; j < segments; ++j)
    std::fprintf(out, "f %ld %ld %ld\n", south, ring_vertex(rings - 1, j),
                 ring_vertex(rings - 1, j + 1));
  if (std::fclose(out) != 0) {
    std::perror(argv[2]);
    return 2;
  }
  return 0;
}
