// Train/val/test splits, 70/15/15 by default: by scene when there are enough scenes, else each
// recording is cut into consecutive time blocks and a sample whose window (t-h..t+H) does not lie
// inside one block is dropped, so no window crosses into another split.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "catf/dataset/samples.h"
#include "catf/dataset/error.h"
#include "catf/dataset/tracks.h"

namespace catf::dataset {

enum class Split : std::uint8_t { Train, Val, Test, None };
const char* split_name(Split split);
Split parse_split(const std::string& name);  // "train", "val", "test"; throws DataError
// What a command's split argument names: "test", "val", "train", or "all" (Split::None, every
// sample); anything else throws DataError saying so.
Split parse_split_or_all(const std::string& name);

struct SplitOptions {
  double train = 0.70, val = 0.15;   // test = the rest
  std::uint64_t seed = 0;            // shuffles scenes before they are dealt out
  std::size_t min_scenes = 10;       // fewer recordings than this: time blocks
};

struct SplitPlan {
  bool by_scene = false;
  std::vector<Split> scene;  // by_scene: the split of each recording
  // Time blocks: per recording, local frames [begin[k], begin[k+1]) belong to block k.
  struct Blocks {
    std::vector<std::int64_t> begin;  // size 4: train, val, test, end
  };
  std::vector<Blocks> blocks;
  int history = 10, future = 50;
};

SplitPlan plan_splits(const std::vector<Recording>& recordings, const SampleOptions& sampling = {},
                      const SplitOptions& options = {});
// The split of a sample, or Split::None when its window straddles two time blocks.
Split split_of(const SplitPlan& plan, const SampleRef& ref);
std::vector<SampleRef> select_split(const SplitPlan& plan, const std::vector<SampleRef>& refs, Split split);

}  // namespace catf::dataset
