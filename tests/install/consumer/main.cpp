// Draws an instance and allocates it with SEARCH through the installed headers.
#include <core/sampler.hpp>
#include <planners/pipeline/pipeline.hpp>

#include <cstdio>

int main() {
  const duet::Scene scene = *duet::scene_preset("paper");
  const duet::Instance inst = duet::draw_instance(scene, 12, 1, 0);
  const duet::RunRecord r = duet::run_pipeline(scene, inst, "search");
  std::printf("relocated %d, switches %d\n", r.relocated(), r.switches());
  return r.success ? 0 : 1;
}
