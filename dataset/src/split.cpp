#include "catf/dataset/split.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "catf/dataset/error.h"
#include "catf/common/random.h"

namespace catf::dataset {

const char* split_name(Split split) {
  switch (split) {
    case Split::Train: return "train";
    case Split::Val: return "val";
    case Split::Test: return "test";
    default: return "none";
  }
}

Split parse_split(const std::string& name) {
  if (name == "train") return Split::Train;
  if (name == "val") return Split::Val;
  if (name == "test") return Split::Test;
  throw DataError("unknown split '" + name + "' (train, val, test)");
}

Split parse_split_or_all(const std::string& name) {
  if (name == "all") return Split::None;
  try {
    return parse_split(name);
  } catch (const DataError&) {  // the same names, and "all", in the message
    throw DataError("split must be test, val, train or all, got '" + name + "'");
  }
}

SplitPlan plan_splits(const std::vector<Recording>& recordings, const SampleOptions& sampling, const SplitOptions& o) {
  if (!(o.train >= 0 && o.val >= 0 && o.train + o.val <= 1.0)) throw DataError("split fractions must be >= 0 and sum to at most 1");
  SplitPlan plan;
  plan.history = sampling.history;
  plan.future = sampling.future;
  const std::size_t n = recordings.size();
  plan.by_scene = n >= std::max<std::size_t>(o.min_scenes, 3);
  if (plan.by_scene) {
    // Deal the scenes out in a seeded shuffle of their ids (so the order of the files does not matter).
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return std::tie(recordings[a].source, recordings[a].scene_id, a) < std::tie(recordings[b].source, recordings[b].scene_id, b);
    });
    Rng rng(o.seed ^ 0x5eedull);
    shuffle(order, rng);
    const std::size_t n_train = static_cast<std::size_t>(std::llround(o.train * static_cast<double>(n)));
    const std::size_t n_val = std::min(n - n_train, static_cast<std::size_t>(std::llround(o.val * static_cast<double>(n))));
    plan.scene.assign(n, Split::Test);
    for (std::size_t i = 0; i < n; ++i)
      plan.scene[order[i]] = i < n_train ? Split::Train : i < n_train + n_val ? Split::Val : Split::Test;
    return plan;
  }
  // Time blocks: the first 70 % of each recording's frames train, the next 15 % val, the rest test.
  for (const Recording& rec : recordings) {
    SplitPlan::Blocks b;
    const double f = static_cast<double>(rec.frame_count);
    const std::int64_t a = static_cast<std::int64_t>(std::llround(o.train * f));
    const std::int64_t c = std::min(rec.frame_count, a + static_cast<std::int64_t>(std::llround(o.val * f)));
    b.begin = {0, a, c, rec.frame_count};
    plan.blocks.push_back(b);
  }
  return plan;
}

Split split_of(const SplitPlan& plan, const SampleRef& ref) {
  if (plan.by_scene) return ref.recording < plan.scene.size() ? plan.scene[ref.recording] : Split::None;
  if (ref.recording >= plan.blocks.size()) return Split::None;
  const std::vector<std::int64_t>& b = plan.blocks[ref.recording].begin;
  // The window, inclusive, clipped at the recording's ends (partial histories and futures).
  const std::int64_t lo = std::max(ref.frame - plan.history, b[0]), hi = std::min(ref.frame + plan.future, b[3] - 1);
  for (int k = 0; k < 3; ++k)
    if (ref.frame >= b[static_cast<std::size_t>(k)] && ref.frame < b[static_cast<std::size_t>(k) + 1])
      return lo >= b[static_cast<std::size_t>(k)] && hi < b[static_cast<std::size_t>(k) + 1] ? static_cast<Split>(k) : Split::None;
  return Split::None;
}

std::vector<SampleRef> select_split(const SplitPlan& plan, const std::vector<SampleRef>& refs, Split split) {
  std::vector<SampleRef> out;
  for (const SampleRef& r : refs)
    if (split_of(plan, r) == split) out.push_back(r);
  return out;
}

}  // namespace catf::dataset
