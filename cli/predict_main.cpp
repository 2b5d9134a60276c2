// catf-predict: the commands that run a network (libtorch). catf hands them over; it can also be
// run directly, with the same arguments.
#include <cstdio>

#include "catf/predictor/predictor.h"
#include "commands.h"

int main(int argc, char** argv) {
  using namespace catf::cli;
  catf::predictor::flush_denormals();  // before libtorch starts its threads, which inherit it
  const Command demo = [](const std::vector<std::string>& args) {
    for (const std::string& a : args)
      if (a == "--map") return map_demo(args);
    return cmd_demo(args);
  };
  return run_main(argc, argv,
                  {{"train", cmd_train}, {"predict", cmd_predict}, {"eval", cmd_eval}, {"calibrate", cmd_calibrate},
                   {"ensemble", cmd_ensemble}, {"model-info", cmd_model_info},
                   {"demo", demo}},
                  [](int, char** argv) {
                    std::fprintf(stderr, "catf-predict: '%s' is a catf command (run catf %s)\n", argv[1], argv[1]);
                    return 2;
                  });
}
