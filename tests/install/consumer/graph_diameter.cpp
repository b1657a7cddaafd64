// For each scan of a connectivity folder: viewpoints, edges and the longest shortest path (metres)
// between included viewpoints, computed with navforge's installed sampler library.
//   graph-diameter CONNECTIVITY_DIR SCAN...
#include <navforge/formats/version.h>
#include <navforge/sampler/house_graph.h>

#include <algorithm>
#include <cstdio>
#include <limits>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: graph-diameter CONNECTIVITY_DIR SCAN...\n");
    return 2;
  }
  std::printf("navforge %s\n", NAVFORGE_VERSION);
  for (int a = 2; a < argc; ++a) {
    auto graph = navforge::HouseGraph::load(argv[1], argv[a]);
    navforge::AllPairs paths(graph);
    double diameter = 0;
    for (int i = 0; i < graph.size(); ++i)
      for (int j = 0; j < graph.size(); ++j)
        if (graph.included(i) && graph.included(j) && paths.reachable(i, j)) diameter = std::max(diameter, paths.distance(i, j));
    std::printf("%s %d %zu %.6f\n", argv[a], graph.size(), graph.num_edges(), diameter);
  }
}
