#include "nn.h"

#include "coverage.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <limits>
#include <sstream>

#include "catf/common/random.h"
#include "catf/predictor/error.h"

namespace catf::predictor::internal {

namespace nn = torch::nn;
using torch::Tensor;

// ---------------------------------------------------------------- batches

Batch BatchBuilder::build(const Features& f, const std::size_t* rows, std::size_t n, bool with_future) {
  const std::int64_t B = static_cast<std::int64_t>(n), T = f.spec.tokens(), H = f.spec.future;
  const std::size_t hs = static_cast<std::size_t>(T) * kStateSize;
  history_.resize(n * hs);
  pose_.resize(n * 3);
  for (std::size_t i = 0; i < n; ++i) {
    std::copy_n(f.history_of(rows[i]), hs, history_.data() + i * hs);
    for (int c = 0; c < 3; ++c) pose_[i * 3 + c] = static_cast<float>(f.pose[rows[i] * 3 + c]);
  }
  Batch b;
  b.history = torch::from_blob(history_.data(), {B, T, kStateSize}, torch::kFloat32);
  b.pose = torch::from_blob(pose_.data(), {B, 3}, torch::kFloat32);
  if (f.spec.neighbours) {
    neighbours_.resize(n * hs);
    for (std::size_t i = 0; i < n; ++i) std::copy_n(f.neighbours_of(rows[i]), hs, neighbours_.data() + i * hs);
    b.neighbours = torch::from_blob(neighbours_.data(), {B, T, kStateSize}, torch::kFloat32);
  } else {
    neighbours_.clear();
  }
  b.map_id.resize(n);
  for (std::size_t i = 0; i < n; ++i) b.map_id[i] = f.map_id.empty() ? 0 : f.map_id[rows[i]];
  b.off_road.resize(n);
  for (std::size_t i = 0; i < n; ++i) b.off_road[i] = rows[i] < f.off_road.size() ? f.off_road[rows[i]] : 0;
  if (with_future) {
    if (H <= 0 || f.future.empty()) throw PredictorError("training needs features with futures");
    const std::size_t fs = static_cast<std::size_t>(H);
    future_.resize(n * fs * 2);
    avail_.resize(n * fs);
    for (std::size_t i = 0; i < n; ++i) {
      std::copy_n(f.future_of(rows[i]), fs * 2, future_.data() + i * fs * 2);
      const std::uint8_t* a = f.future_avail_of(rows[i]);
      for (std::size_t t = 0; t < fs; ++t) avail_[i * fs + t] = a[t] ? 1.0f : 0.0f;
    }
    b.future = torch::from_blob(future_.data(), {B, H, 2}, torch::kFloat32);
    b.future_avail = torch::from_blob(avail_.data(), {B, H}, torch::kFloat32);
  }
  if (f.spec.raster_size > 0) {
    const std::int64_t S = f.spec.raster_size;
    const std::size_t rb = f.raster_bytes();
    if (!raster_u8_.defined() || raster_u8_.size(0) < B) {
      raster_u8_ = torch::empty({B, S, S, 3}, torch::kUInt8);
      raster_f_ = torch::empty({B, 3, S, S}, torch::kFloat32);
    }
    std::uint8_t* dst = raster_u8_.data_ptr<std::uint8_t>();
    for (std::size_t i = 0; i < n; ++i) std::copy_n(f.raster_of(rows[i]), rb, dst + i * rb);
    Tensor out = raster_f_.narrow(0, 0, B);
    out.copy_(raster_u8_.narrow(0, 0, B).permute({0, 3, 1, 2}));
    out.mul_(1.0f / 255.0f);
    b.raster = out;
  }
  return b;
}

// ---------------------------------------------------------------- dropout

namespace {

// Each thread's dropout stream: a SplitMix64 state advanced by every mask drawn.
thread_local std::uint64_t t_dropout_state = 0x853c49e6748fea9bull;

// Inverted dropout whose mask comes from the calling thread's stream: deterministic per thread
// (so data-parallel copies on their own threads repeat exactly) and about 10x cheaper than
// drawing each element from libtorch's shared Mersenne Twister.
struct Dropout : public torch::autograd::Function<Dropout> {
  static Tensor forward(torch::autograd::AutogradContext* ctx, const Tensor& x, double p) {
    Tensor mask = torch::empty(x.sizes(), x.options());
    float* m = mask.data_ptr<float>();
    const std::int64_t n = mask.numel();
    const std::uint64_t threshold = static_cast<std::uint64_t>(p * 4294967296.0);
    const float keep = static_cast<float>(1.0 / (1.0 - p));
    std::uint64_t state = splitmix64(t_dropout_state);
    for (std::int64_t i = 0; i < n; i += 2) {
      const std::uint64_t r = splitmix64(state);
      m[i] = (r & 0xffffffffull) < threshold ? 0.0f : keep;
      if (i + 1 < n) m[i + 1] = (r >> 32) < threshold ? 0.0f : keep;
    }
    ctx->save_for_backward({mask});
    return x * mask;
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad) {
    return {grad[0] * ctx->get_saved_variables()[0], Tensor()};
  }
};

}  // namespace

void seed_dropout(std::uint64_t seed) { t_dropout_state = seed; }

Tensor apply_dropout(const Tensor& x, double p, bool training) {
  if (!(p > 0.0) || !training) return x;
  return Dropout::apply(x.contiguous(), p);
}

void BatchBuilder::cut_histories(double fraction, std::uint64_t seed, std::int64_t rows) {
  if (!(fraction > 0.0) || history_.empty()) return;
  const std::size_t hs = history_.size() / static_cast<std::size_t>(rows), T = hs / kStateSize;
  if (T < 2) return;
  for (std::int64_t i = 0; i < rows; ++i) {
    std::uint64_t state = seed ^ (static_cast<std::uint64_t>(i) * 0xD1B54A32D192ED03ull);
    if (splitmix64_uniform(state) >= fraction) continue;
    const std::size_t cut = 1 + static_cast<std::size_t>(splitmix64(state) % (T - 1));  // 1..T-1 oldest states
    std::fill_n(history_.data() + static_cast<std::size_t>(i) * hs, cut * kStateSize, 0.0f);
    if (!neighbours_.empty()) std::fill_n(neighbours_.data() + static_cast<std::size_t>(i) * hs, cut * kStateSize, 0.0f);
  }
}

namespace {

// An agent's box in the raster (the target's green, the others' blue, faded towards the road's
// grey): green or blue above red. The map's colours (greys, the olive divider, the unmapped
// purple, black) are not.
bool agent_pixel(float r, float g, float b) { return g > r + 10.0f / 255.0f || b > r + 10.0f / 255.0f; }

}  // namespace

void BatchBuilder::crop_maps(double fraction, std::uint64_t seed, std::int64_t rows, double resolution) {
  if (!(fraction > 0.0) || !raster_f_.defined()) return;
  const std::int64_t S = raster_f_.size(2);
  const std::size_t plane = static_cast<std::size_t>(S * S);
  const float fill[3] = {kUnmappedColour.r / 255.0f, kUnmappedColour.g / 255.0f, kUnmappedColour.b / 255.0f};
  // The agent sits at (S/4, S/2) (dataset::RasterOptions' default placement), forward along +u.
  const double u0 = 0.25 * static_cast<double>(S), v0 = 0.5 * static_cast<double>(S);
  for (std::int64_t i = 0; i < rows; ++i) {
    std::uint64_t state = seed ^ (static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull);
    if (splitmix64_uniform(state) >= fraction) continue;
    // The rectangle: its orientation, half-sides, and centre relative to the agent in its own
    // axes (the agent inside it); drawn in this order.
    const double phi = 2.0 * M_PI * splitmix64_uniform(state);
    const double a = 4.0 + 56.0 * splitmix64_uniform(state);
    const double b = 4.0 + 56.0 * splitmix64_uniform(state);
    const double ca = a * (2.0 * splitmix64_uniform(state) - 1.0);
    const double cb = b * (2.0 * splitmix64_uniform(state) - 1.0);
    const double c = std::cos(phi), s = std::sin(phi);
    float* px = raster_f_.data_ptr<float>() + static_cast<std::size_t>(i) * 3 * plane;
    for (std::int64_t v = 0; v < S; ++v)
      for (std::int64_t u = 0; u < S; ++u) {
        const double fwd = (static_cast<double>(u) - u0) * resolution, left = (v0 - static_cast<double>(v)) * resolution;
        const double pa = c * fwd + s * left - ca, pb = -s * fwd + c * left - cb;
        if (std::fabs(pa) <= a && std::fabs(pb) <= b) continue;
        const std::size_t k = static_cast<std::size_t>(v * S + u);
        if (agent_pixel(px[k], px[plane + k], px[2 * plane + k])) continue;
        for (int ch = 0; ch < 3; ++ch) px[static_cast<std::size_t>(ch) * plane + k] = fill[ch];
      }
  }
}

// ---------------------------------------------------------------- base

NetImpl::NetImpl(const ModelConfig& config) : config_(config) {
  log_sigma = register_parameter("log_sigma", torch::zeros({2}));
  state_scale_ = register_buffer("state_scale", torch::tensor({0.1f, 0.1f, 0.1f, 0.1f, 1.0f, 1.0f, 1.0f}));
}

std::size_t NetImpl::parameter_count() const {
  std::size_t n = 0;
  for (const Tensor& p : parameters()) n += static_cast<std::size_t>(p.numel());
  return n;
}

Tensor sinusoid_encoding(std::int64_t length, std::int64_t d) {
  Tensor pe = torch::zeros({length, d});
  auto a = pe.accessor<float, 2>();
  for (std::int64_t pos = 0; pos < length; ++pos)
    for (std::int64_t i = 0; i < d; i += 2) {
      const double angle = static_cast<double>(pos) / std::pow(10000.0, static_cast<double>(i) / static_cast<double>(d));
      a[pos][i] = static_cast<float>(std::sin(angle));
      if (i + 1 < d) a[pos][i + 1] = static_cast<float>(std::cos(angle));
    }
  return pe;
}

// ---------------------------------------------------------------- attention

AttentionImpl::AttentionImpl(int d, int heads, double dropout)
    : d_(d), heads_(heads), dk_(d / heads), dropout_(dropout) {
  q_ = register_module("q", nn::Linear(d, d));
  kv_ = register_module("kv", nn::Linear(d, 2 * d));
  o_ = register_module("o", nn::Linear(d, d));
}

std::pair<Tensor, Tensor> AttentionImpl::keys_values(const Tensor& source, const Tensor& E) {
  Tensor kv = kv_->forward(source);             // (B, L, 2D)
  if (E.defined()) kv = torch::matmul(E, kv);   // (B, p, 2D): one projection for keys and values
  const std::int64_t B = kv.size(0), L = kv.size(1);
  kv = kv.view({B, L, 2, heads_, dk_}).permute({2, 0, 3, 1, 4});  // (2, B, h, L, d_k)
  return {kv[0], kv[1]};
}

Tensor AttentionImpl::attend(const Tensor& query, const Tensor& k, const Tensor& v, const Tensor& mask) {
  const std::int64_t B = query.size(0), Lq = query.size(1);
  const Tensor q = q_->forward(query).view({B, Lq, heads_, dk_}).transpose(1, 2);  // (B, h, Lq, d_k)
  Tensor scores = torch::matmul(q, k.transpose(-2, -1)).mul_(1.0 / std::sqrt(static_cast<double>(dk_)));
  if (mask.defined()) scores = scores + mask;
  Tensor attn = torch::softmax(scores, -1);
  attn = apply_dropout(attn, dropout_, is_training());
  const Tensor out = torch::matmul(attn, v).transpose(1, 2).reshape({B, Lq, d_});
  return o_->forward(out);
}

Tensor AttentionImpl::forward(const Tensor& query, const Tensor& source, const Tensor& mask, const Tensor& E) {
  auto [k, v] = keys_values(source, E);
  return attend(query, k, v, mask);
}

FeedForwardImpl::FeedForwardImpl(int d, int hidden, const std::string& activation, double dropout)
    : activation_(activation == "relu" ? 1 : activation == "gelu" ? 2 : 0), dropout_(dropout) {
  a_ = register_module("a", nn::Linear(d, hidden));
  b_ = register_module("b", nn::Linear(hidden, d));
}

Tensor FeedForwardImpl::forward(const Tensor& x) {
  Tensor h = a_->forward(x);
  h = activation_ == 1 ? torch::relu(h) : activation_ == 2 ? torch::gelu(h) : torch::sigmoid(h);
  h = apply_dropout(h, dropout_, is_training());
  return b_->forward(h);
}

namespace {


nn::LayerNorm layer_norm(int d) { return nn::LayerNorm(nn::LayerNormOptions({d})); }

}  // namespace

EncoderLayerImpl::EncoderLayerImpl(const ModelConfig& c) : dropout_(c.dropout) {
  self_ = register_module("self", Attention(c.d_model, c.heads, c.dropout));
  ffn_ = register_module("ffn", FeedForward(c.d_model, c.ffn, c.activation, c.dropout));
  n1_ = register_module("n1", layer_norm(c.d_model));
  n2_ = register_module("n2", layer_norm(c.d_model));
}

Tensor EncoderLayerImpl::forward(const Tensor& x0, const Tensor& E) {
  Tensor x = n1_->forward(x0 + apply_dropout(self_->forward(x0, x0, {}, E), dropout_, is_training()));
  return n2_->forward(x + apply_dropout(ffn_->forward(x), dropout_, is_training()));
}

DecoderLayerImpl::DecoderLayerImpl(const ModelConfig& c) : dropout_(c.dropout) {
  self_ = register_module("self", Attention(c.d_model, c.heads, c.dropout));
  cross_ = register_module("cross", Attention(c.d_model, c.heads, c.dropout));
  ffn_ = register_module("ffn", FeedForward(c.d_model, c.ffn, c.activation, c.dropout));
  n1_ = register_module("n1", layer_norm(c.d_model));
  n2_ = register_module("n2", layer_norm(c.d_model));
  n3_ = register_module("n3", layer_norm(c.d_model));
}

Tensor DecoderLayerImpl::cross_attend(const Tensor& x, const Tensor& mk, const Tensor& mv) {
  // The K hypotheses of an agent share its memory: their queries are laid side by side along the
  // query axis, (B*K, J, D) -> (B, K*J, D), so no copy of the memory per hypothesis is made.
  const std::int64_t B = mk.size(0), BK = x.size(0), J = x.size(1), D = x.size(2);
  return cross_->attend(x.reshape({B, (BK / B) * J, D}), mk, mv, {}).view({BK, J, D});
}

Tensor DecoderLayerImpl::forward(const Tensor& x0, const Tensor& causal, const Tensor& mk, const Tensor& mv) {
  const bool t = is_training();
  Tensor x = n1_->forward(x0 + apply_dropout(self_->forward(x0, x0, causal), dropout_, t));
  x = n2_->forward(x + apply_dropout(cross_attend(x, mk, mv), dropout_, t));
  return n3_->forward(x + apply_dropout(ffn_->forward(x), dropout_, t));
}

Tensor DecoderLayerImpl::step(const Tensor& x0, Tensor& cache_k, Tensor& cache_v, std::int64_t j, const Tensor& mk,
                              const Tensor& mv) {
  const bool t = is_training();
  auto [k, v] = self_->keys_values(x0, {});  // (B*K, h, 1, d_k)
  cache_k.narrow(2, j, 1).copy_(k);
  cache_v.narrow(2, j, 1).copy_(v);
  Tensor a = self_->attend(x0, cache_k.narrow(2, 0, j + 1), cache_v.narrow(2, 0, j + 1), {});
  Tensor x = n1_->forward(x0 + apply_dropout(a, dropout_, t));
  x = n2_->forward(x + apply_dropout(cross_attend(x, mk, mv), dropout_, t));
  return n3_->forward(x + apply_dropout(ffn_->forward(x), dropout_, t));
}

// ---------------------------------------------------------------- backbones

namespace {

enum class Act { None, Relu, Hswish };

Tensor activate(const Tensor& x, Act a) {
  switch (a) {
    case Act::Relu: return torch::relu(x);
    case Act::Hswish: return torch::hardswish(x);
    case Act::None: break;
  }
  return x;
}

class ConvBnImpl : public nn::Module {
 public:
  ConvBnImpl(std::int64_t in, std::int64_t out, std::int64_t k, std::int64_t stride, std::int64_t groups, Act act)
      : act_(act) {
    conv_ = register_module("conv", nn::Conv2d(nn::Conv2dOptions(in, out, k).stride(stride).padding(k / 2).groups(groups).bias(false)));
    bn_ = register_module("bn", nn::BatchNorm2d(out));
  }
  Tensor forward(const Tensor& x) { return activate(bn_->forward(conv_->forward(x)), act_); }

 private:
  nn::Conv2d conv_{nullptr};
  nn::BatchNorm2d bn_{nullptr};
  Act act_;
};
TORCH_MODULE(ConvBn);

std::int64_t make_divisible(std::int64_t v, std::int64_t d = 8) { return std::max(d, (v + d / 2) / d * d); }

class SqueezeExciteImpl : public nn::Module {
 public:
  explicit SqueezeExciteImpl(std::int64_t c) {
    const std::int64_t s = make_divisible(c / 4);
    a_ = register_module("a", nn::Conv2d(nn::Conv2dOptions(c, s, 1)));
    b_ = register_module("b", nn::Conv2d(nn::Conv2dOptions(s, c, 1)));
  }
  Tensor forward(const Tensor& x) {
    Tensor s = x.mean({2, 3}, true);
    s = torch::hardsigmoid(b_->forward(torch::relu(a_->forward(s))));
    return x * s;
  }

 private:
  nn::Conv2d a_{nullptr}, b_{nullptr};
};
TORCH_MODULE(SqueezeExcite);

// MobileNetV3's bottleneck: 1x1 expansion, depthwise k x k, optional squeeze-excite, 1x1 projection.
class InvertedResidualImpl : public nn::Module {
 public:
  InvertedResidualImpl(std::int64_t in, std::int64_t k, std::int64_t exp, std::int64_t out, bool se, Act act,
                       std::int64_t stride)
      : residual_(stride == 1 && in == out) {
    body_ = register_module("body", nn::Sequential());
    if (exp != in) body_->push_back(ConvBn(in, exp, 1, 1, 1, act));
    body_->push_back(ConvBn(exp, exp, k, stride, exp, act));
    if (se) body_->push_back(SqueezeExcite(exp));
    body_->push_back(ConvBn(exp, out, 1, 1, 1, Act::None));
  }
  Tensor forward(const Tensor& x) {
    Tensor y = body_->forward(x);
    return residual_ ? x + y : y;
  }

 private:
  nn::Sequential body_{nullptr};
  bool residual_;
};
TORCH_MODULE(InvertedResidual);

// ResNet's basic block.
class BasicBlockImpl : public nn::Module {
 public:
  BasicBlockImpl(std::int64_t in, std::int64_t out, std::int64_t stride) {
    a_ = register_module("a", ConvBn(in, out, 3, stride, 1, Act::Relu));
    b_ = register_module("b", ConvBn(out, out, 3, 1, 1, Act::None));
    if (stride != 1 || in != out) short_ = register_module("short", ConvBn(in, out, 1, stride, 1, Act::None));
  }
  Tensor forward(const Tensor& x) {
    const Tensor s = short_ ? short_->forward(x) : x;
    return torch::relu(b_->forward(a_->forward(x)) + s);
  }

 private:
  ConvBn a_{nullptr}, b_{nullptr}, short_{nullptr};
};
TORCH_MODULE(BasicBlock);

// ResNet's bottleneck block (ResNet-50): 1x1 to `mid`, 3x3 (strided), 1x1 to 4 x mid.
class BottleneckImpl : public nn::Module {
 public:
  BottleneckImpl(std::int64_t in, std::int64_t mid, std::int64_t stride) {
    a_ = register_module("a", ConvBn(in, mid, 1, 1, 1, Act::Relu));
    b_ = register_module("b", ConvBn(mid, mid, 3, stride, 1, Act::Relu));
    c_ = register_module("c", ConvBn(mid, 4 * mid, 1, 1, 1, Act::None));
    if (stride != 1 || in != 4 * mid) short_ = register_module("short", ConvBn(in, 4 * mid, 1, stride, 1, Act::None));
  }
  Tensor forward(const Tensor& x) {
    const Tensor s = short_ ? short_->forward(x) : x;
    return torch::relu(c_->forward(b_->forward(a_->forward(x))) + s);
  }

 private:
  ConvBn a_{nullptr}, b_{nullptr}, c_{nullptr}, short_{nullptr};
};
TORCH_MODULE(Bottleneck);

struct Bneck {
  std::int64_t k, exp, out;
  bool se;
  Act act;
  std::int64_t stride;
};

}  // namespace

BackboneImpl::BackboneImpl(const std::string& layout) {
  body_ = register_module("body", nn::Sequential());
  if (layout == "conv_tiny") {
    // Four strided convolutions with ReLU, no normalisation: 64 x 64 -> 4 x 4 x 96. Plain dense
    // convolutions run well in oneDNN on a CPU, where depthwise ones and batch normalisation
    // (forward and backward) cost more than their arithmetic suggests.
    const std::int64_t widths[] = {24, 48, 64, 96};
    std::int64_t c = 3;
    for (int s = 0; s < 4; ++s) {
      const std::int64_t k = s == 0 ? 5 : 3;
      body_->push_back(nn::Conv2d(nn::Conv2dOptions(c, widths[s], k).stride(2).padding(k / 2)));
      body_->push_back(nn::ReLU());
      c = widths[s];
    }
    features_ = c;
  } else if (layout == "mnv3_tiny" || layout == "mnv3_small") {
    const bool small = layout == "mnv3_small";
    // MobileNetV3-Small (Howard et al. 2019, table 2) and a shorter variant for 64 x 64 rasters.
    const std::vector<Bneck> blocks =
        small ? std::vector<Bneck>{{3, 16, 16, true, Act::Relu, 2},    {3, 72, 24, false, Act::Relu, 2},
                                   {3, 88, 24, false, Act::Relu, 1},   {5, 96, 40, true, Act::Hswish, 2},
                                   {5, 240, 40, true, Act::Hswish, 1}, {5, 240, 40, true, Act::Hswish, 1},
                                   {5, 120, 48, true, Act::Hswish, 1}, {5, 144, 48, true, Act::Hswish, 1},
                                   {5, 288, 96, true, Act::Hswish, 2}, {5, 576, 96, true, Act::Hswish, 1},
                                   {5, 576, 96, true, Act::Hswish, 1}}
              : std::vector<Bneck>{{3, 32, 16, true, Act::Relu, 2},
                                   {3, 64, 24, false, Act::Relu, 2},
                                   {3, 72, 24, false, Act::Relu, 1},
                                   {5, 96, 40, true, Act::Hswish, 2},
                                   {5, 160, 40, true, Act::Hswish, 1}};
    body_->push_back(ConvBn(3, 16, 3, 2, 1, Act::Hswish));
    std::int64_t c = 16;
    for (const Bneck& b : blocks) {
      body_->push_back(InvertedResidual(c, b.k, b.exp, b.out, b.se, b.act, b.stride));
      c = b.out;
    }
    features_ = small ? 576 : 96;
    body_->push_back(ConvBn(c, features_, 1, 1, 1, Act::Hswish));
  } else if (layout == "resnet_tiny" || layout == "resnet18") {
    const bool big = layout == "resnet18";
    if (big) {
      body_->push_back(ConvBn(3, 64, 7, 2, 1, Act::Relu));
      body_->push_back(nn::MaxPool2d(nn::MaxPool2dOptions(3).stride(2).padding(1)));
    } else {
      body_->push_back(ConvBn(3, 32, 3, 2, 1, Act::Relu));
    }
    const std::vector<std::int64_t> widths = big ? std::vector<std::int64_t>{64, 128, 256, 512}
                                                 : std::vector<std::int64_t>{32, 64, 128, 128};
    std::int64_t c = big ? 64 : 32;
    for (std::size_t s = 0; s < widths.size(); ++s)
      for (int b = 0; b < (big ? 2 : 1); ++b) {
        body_->push_back(BasicBlock(c, widths[s], (s > 0 && b == 0) ? 2 : 1));
        c = widths[s];
      }
    features_ = c;
  } else if (layout == "resnet50") {
    // He et al. 2016, table 1: stages of 3, 4, 6 and 3 bottlenecks; 2048 features.
    body_->push_back(ConvBn(3, 64, 7, 2, 1, Act::Relu));
    body_->push_back(nn::MaxPool2d(nn::MaxPool2dOptions(3).stride(2).padding(1)));
    const std::int64_t depth[] = {3, 4, 6, 3}, mid[] = {64, 128, 256, 512};
    std::int64_t c = 64;
    for (int s = 0; s < 4; ++s)
      for (std::int64_t b = 0; b < depth[s]; ++b) {
        body_->push_back(Bottleneck(c, mid[s], (s > 0 && b == 0) ? 2 : 1));
        c = 4 * mid[s];
      }
    features_ = c;
  } else {
    throw PredictorError("unknown backbone '" + layout + "'");
  }
}

Tensor BackboneImpl::forward(const Tensor& x) { return body_->forward(x).mean({2, 3}); }

// ---------------------------------------------------------------- transformer

TransformerNetImpl::TransformerNetImpl(const ModelConfig& c) : NetImpl(c) {
  const std::int64_t T = c.tokens(), D = c.d_model, K = c.modes, J = c.decoder_tokens(), C = c.decoder_chunk;
  std::int64_t in = kStateSize;
  if (c.kind != ModelKind::Tf) {
    backbone_ = register_module("backbone", Backbone(c.backbone));
    in += backbone_->features();
  }
  in_proj_ = register_module("in_proj", nn::Linear(in, D));
  for (int l = 0; l < c.layers; ++l) enc_.push_back(register_module("enc" + std::to_string(l), EncoderLayer(c)));
  for (int l = 0; l < c.layers; ++l) dec_.push_back(register_module("dec" + std::to_string(l), DecoderLayer(c)));
  if (queries()) {
    // Each mode query's decoded state gives its trajectory (H x 2 offsets from the constant
    // velocity extrapolation, zero at the start: the untrained model is constant velocity) and
    // its logit.
    head_ = register_module("head", nn::Linear(D, 2 * c.future));
    {
      torch::NoGradGuard no_grad;
      head_->weight.mul_(0.1);
      head_->bias.zero_();
    }
    conf1_ = register_module("conf1", nn::Linear(D, D));
    conf2_ = register_module("conf2", nn::Linear(D, 1));
  } else {
    tok_proj_ = register_module("tok_proj", nn::Linear(4, D));
    head_ = register_module("head", nn::Linear(D, 2 * C));
    conf1_ = register_module("conf1", nn::Linear(D, D));
    conf2_ = register_module("conf2", nn::Linear(D, K));
  }
  const std::int64_t queries_n = queries() && c.decoder_modes > 0 ? c.decoder_modes : K;
  mode_emb_ = register_parameter("mode_emb", torch::randn({queries_n, D}) * 0.5);
  if (c.kind == ModelKind::CatfLinear) {
    // One projection E (p x T), shared by every layer, head, key and value (Linformer's
    // "layerwise sharing"); Xavier-normal initialised.
    E_ = register_parameter("E", torch::randn({c.linear_p, T}) * std::sqrt(2.0 / static_cast<double>(c.linear_p + T)));
  }
  pe_ = register_buffer("pe", sinusoid_encoding(std::max(T, J), D));
  causal_ = register_buffer("causal", torch::full({J, J}, -std::numeric_limits<float>::infinity()).triu(1));
  chunk_index_ = register_buffer("chunk_index", torch::arange(0, J * C, C, torch::kLong));
}

Tensor TransformerNetImpl::encode(const Batch& b) {
  const std::int64_t B = b.size(), T = config_.tokens();
  if (b.history.size(1) != T) throw PredictorError("batch history length differs from the model's");
  Tensor x = b.history * state_scale_;
  if (backbone_) {
    if (!b.raster.defined()) throw PredictorError("this model needs rasters");
    const Tensor f = backbone_->forward(b.raster);  // (B, F)
    x = torch::cat({x, f.unsqueeze(1).expand({B, T, f.size(1)})}, 2);
  }
  x = in_proj_->forward(x) + pe_.narrow(0, 0, T);
  x = apply_dropout(x, config_.dropout, is_training());
  for (EncoderLayer& layer : enc_) x = layer->forward(x, E_);
  return x;
}

Tensor TransformerNetImpl::first_displacement(const Batch& b) {
  const std::int64_t T = b.history.size(1);
  if (T < 2) return torch::zeros({b.size(), 2});
  const Tensor last = b.history.select(1, T - 1), prev = b.history.select(1, T - 2);
  return (last.narrow(1, 0, 2) - prev.narrow(1, 0, 2)) * prev.narrow(1, 6, 1);
}

Tensor TransformerNetImpl::tokens_from(const Tensor& positions, const Tensor& first_disp) {
  // Anchors: the origin, then the position at the end of each chunk before the token.
  const std::int64_t N = positions.size(0), C = config_.decoder_chunk;
  const Tensor ext = torch::cat({torch::zeros({N, 1, 2}), positions}, 1);  // (N, H + 1, 2)
  const Tensor anchors = ext.index_select(1, chunk_index_);                // (N, J, 2)
  Tensor disp = first_disp.unsqueeze(1);
  if (anchors.size(1) > 1) {
    const std::int64_t J = anchors.size(1);
    const Tensor d = (anchors.narrow(1, 1, J - 1) - anchors.narrow(1, 0, J - 1)) / static_cast<double>(C);
    disp = torch::cat({disp, d}, 1);
  }
  return torch::cat({anchors * 0.1, disp}, 2);  // (N, J, 4)
}

Tensor TransformerNetImpl::teacher_tokens(const Batch& b) {
  if (!b.future.defined()) throw PredictorError("teacher forcing needs the future");
  return tokens_from(b.future, first_displacement(b));
}

Tensor TransformerNetImpl::embed(const Tensor& tokens, std::int64_t offset, std::int64_t batch) {
  const std::int64_t L = tokens.size(1);
  Tensor x = tok_proj_->forward(tokens) + mode_emb_.repeat({batch, 1}).unsqueeze(1) + pe_.narrow(0, offset, L);
  return apply_dropout(x, config_.dropout, is_training());
}

Tensor TransformerNetImpl::decode_parallel(const Tensor& memory, const Tensor& tokens) {
  const std::int64_t B = memory.size(0), J = tokens.size(1), C = config_.decoder_chunk;
  Tensor x = embed(tokens, 0, B);
  const Tensor mask = causal_.narrow(0, 0, J).narrow(1, 0, J);
  for (DecoderLayer& layer : dec_) {
    auto [mk, mv] = layer->cross()->keys_values(memory, E_);
    x = layer->forward(x, mask, mk, mv);
  }
  return head_->forward(x).view({tokens.size(0), J, C, 2});
}

TransformerNetImpl::DecoderCache TransformerNetImpl::decoder_cache(const Tensor& memory, std::int64_t rows,
                                                                  std::int64_t tokens) {
  const std::int64_t h = config_.heads, dk = config_.d_model / config_.heads;
  DecoderCache cache;
  for (DecoderLayer& layer : dec_) {
    cache.cross.push_back(layer->cross()->keys_values(memory, E_));
    cache.keys.push_back(torch::empty({rows, h, tokens, dk}));
    cache.values.push_back(torch::empty({rows, h, tokens, dk}));
  }
  return cache;
}

Tensor TransformerNetImpl::decode_step(DecoderCache& cache, Tensor x, std::int64_t j) {
  for (std::size_t l = 0; l < dec_.size(); ++l)
    x = dec_[l]->step(x, cache.keys[l], cache.values[l], j, cache.cross[l].first, cache.cross[l].second);
  return x;
}

Tensor TransformerNetImpl::decode_incremental(const Tensor& memory, const Tensor& tokens) {
  const std::int64_t B = memory.size(0), BK = tokens.size(0), J = tokens.size(1), C = config_.decoder_chunk;
  DecoderCache cache = decoder_cache(memory, BK, J);
  std::vector<Tensor> out;
  for (std::int64_t j = 0; j < J; ++j)
    out.push_back(head_->forward(decode_step(cache, embed(tokens.narrow(1, j, 1), j, B), j)).view({BK, 1, C, 2}));
  return torch::cat(out, 1);
}

Tensor TransformerNetImpl::positions_from(const Tensor& tokens, const Tensor& deltas) {
  // Each token's steps start at its anchor: p = anchor + cumulative displacement.
  const std::int64_t N = tokens.size(0), J = tokens.size(1), C = deltas.size(2);
  const Tensor anchors = tokens.narrow(2, 0, 2) * 10.0;  // (N, J, 2)
  const Tensor p = anchors.unsqueeze(2) + deltas.cumsum(2);  // (N, J, C, 2)
  return p.reshape({N, J * C, 2}).narrow(1, 0, config_.future);
}

Tensor TransformerNetImpl::logits_from(const Tensor& memory) {
  return conf2_->forward(torch::relu(conf1_->forward(memory.mean(1))));
}

Tensor TransformerNetImpl::constant_velocity(const Batch& b) {
  // The velocity at t (agent frame, m/s) carried on: (B, 1, H, 2).
  const std::int64_t B = b.size(), T = b.history.size(1), H = config_.future;
  const Tensor v = b.history.select(1, T - 1).narrow(1, 2, 2);                           // (B, 2)
  const Tensor t = torch::arange(1, H + 1, torch::kFloat32).mul_(config_.dt).view({1, H, 1});  // (1, H, 1)
  return (v.view({B, 1, 2}) * t).view({B, 1, H, 2});
}

NetOutput select_modes(const NetOutput& all, std::int64_t k, double radius) {
  const Tensor traj = all.traj.contiguous(), prob = torch::softmax(all.logits, 1).contiguous();
  const std::int64_t B = traj.size(0), M = traj.size(1), H = traj.size(2);
  Tensor out = torch::empty({B, k, H, 2});
  Tensor conf = torch::empty({B, k});
  const float* t = traj.data_ptr<float>();
  const float* p = prob.data_ptr<float>();
  float* o = out.data_ptr<float>();
  float* c = conf.data_ptr<float>();
  const double r2 = radius * radius;
  std::vector<std::int64_t> order(static_cast<std::size_t>(M)), owner(static_cast<std::size_t>(M));
  std::vector<std::int64_t> chosen;
  std::vector<double> mass;
  for (std::int64_t b = 0; b < B; ++b) {
    const float* tb = t + b * M * H * 2;
    const float* pb = p + b * M;
    const auto end_of = [&](std::int64_t m) { return tb + (m * H + H - 1) * 2; };
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::int64_t x, std::int64_t y) { return pb[x] > pb[y]; });
    chosen.clear();
    mass.clear();
    // Greedy: the most confident unclaimed hypothesis is chosen; a later one whose end lies within
    // the radius of a chosen one's end gives it its confidence.
    for (std::int64_t m : order) {
      std::int64_t near = -1;
      double best = r2;
      for (std::size_t s = 0; s < chosen.size(); ++s) {
        const float* a = end_of(chosen[s]);
        const float* e = end_of(m);
        const double d = (a[0] - e[0]) * (a[0] - e[0]) + (a[1] - e[1]) * (a[1] - e[1]);
        if (d <= best) best = d, near = static_cast<std::int64_t>(s);
      }
      if (near < 0 && static_cast<std::int64_t>(chosen.size()) < k) {
        owner[static_cast<std::size_t>(m)] = static_cast<std::int64_t>(chosen.size());
        chosen.push_back(m);
        mass.push_back(pb[m]);
      } else if (near >= 0) {
        owner[static_cast<std::size_t>(m)] = near;
        mass[static_cast<std::size_t>(near)] += pb[m];
      } else {
        owner[static_cast<std::size_t>(m)] = -1;  // beyond the K chosen and near none: dropped
      }
    }
    // Fewer than K apart: the most confident absorbed ones fill the rest, taking their own back.
    for (std::int64_t m : order) {
      if (static_cast<std::int64_t>(chosen.size()) >= k) break;
      if (std::find(chosen.begin(), chosen.end(), m) != chosen.end() || owner[static_cast<std::size_t>(m)] < 0) continue;
      mass[static_cast<std::size_t>(owner[static_cast<std::size_t>(m)])] -= pb[m];
      chosen.push_back(m);
      mass.push_back(pb[m]);
    }
    double total = 0.0;
    for (double v : mass) total += std::max(v, 0.0);
    for (std::int64_t s = 0; s < k; ++s) {
      std::copy_n(tb + chosen[static_cast<std::size_t>(s)] * H * 2, H * 2, o + (b * k + s) * H * 2);
      c[b * k + s] = static_cast<float>(std::max(mass[static_cast<std::size_t>(s)], 0.0) / std::max(total, 1e-12));
    }
  }
  return NetOutput{out, torch::log(conf.clamp_min(1e-12))};
}

NetOutput TransformerNetImpl::forward_queries(const Batch& b) {
  const std::int64_t B = b.size(), K = mode_emb_.size(0), T = config_.tokens(), H = config_.future;
  const Tensor memory = encode(b);
  // Queries: the mode embeddings plus the encoding of the present state, decoded together.
  Tensor x = mode_emb_.unsqueeze(0) + memory.select(1, T - 1).unsqueeze(1);  // (B, K, D)
  x = apply_dropout(x, config_.dropout, is_training());
  for (DecoderLayer& layer : dec_) {
    auto [mk, mv] = layer->cross()->keys_values(memory, E_);
    x = layer->forward(x, {}, mk, mv);
  }
  const Tensor offsets = head_->forward(x).view({B, K, H, 2});
  const Tensor logits = conf2_->forward(torch::relu(conf1_->forward(x))).view({B, K});
  return NetOutput{constant_velocity(b) + offsets, logits};
}

NetOutput TransformerNetImpl::forward_train(const Batch& b) {
  if (queries()) return forward_queries(b);
  const std::int64_t B = b.size(), K = config_.modes, H = config_.future;
  const Tensor memory = encode(b);
  Tensor tokens = teacher_tokens(b).repeat_interleave(K, 0);  // (B*K, J, 4): teacher forcing
  if (config_.decoder_passes > 1) {
    // Parallel scheduled sampling: the teacher-forced pass and each further pass but the last run
    // without gradient; each later pass reads the hypotheses of the one before, so the trained
    // pass sees its own kind of errors in its inputs, as autoregressive inference does.
    const Tensor first = first_displacement(b).repeat_interleave(K, 0);
    torch::NoGradGuard no_grad;
    for (int pass = 1; pass < config_.decoder_passes; ++pass)
      tokens = tokens_from(positions_from(tokens, decode_parallel(memory, tokens)), first);
  }
  const Tensor pos = positions_from(tokens, decode_parallel(memory, tokens));
  return NetOutput{pos.view({B, K, H, 2}), logits_from(memory)};
}

NetOutput TransformerNetImpl::forward_hypotheses(const Batch& b) {
  return queries() ? forward_queries(b) : forward_infer(b);
}

NetOutput TransformerNetImpl::forward_infer(const Batch& b) {
  if (queries()) {
    const NetOutput all = forward_queries(b);
    if (config_.mode_selection == "coverage")
      return select_modes_by_coverage(all, config_.modes, coverage_options(b, config_));
    if (mode_emb_.size(0) == config_.modes) return all;
    return select_modes(all, config_.modes, config_.merge_radius);
  }
  const std::int64_t B = b.size(), K = config_.modes, H = config_.future, BK = B * K;
  const std::int64_t J = config_.decoder_tokens(), C = config_.decoder_chunk;
  const Tensor memory = encode(b);
  DecoderCache cache = decoder_cache(memory, BK, J);
  Tensor anchor = torch::zeros({BK, 2});
  Tensor disp = first_displacement(b).repeat_interleave(K, 0);
  Tensor out = torch::empty({BK, J * C, 2});
  for (std::int64_t j = 0; j < J; ++j) {
    const Tensor token = torch::cat({anchor * 0.1, disp}, 1).unsqueeze(1);  // (BK, 1, 4)
    const Tensor x = decode_step(cache, embed(token, j, B), j);
    const Tensor p = anchor.unsqueeze(1) + head_->forward(x).view({BK, C, 2}).cumsum(1);  // (BK, C, 2)
    out.narrow(1, j * C, C).copy_(p);
    const Tensor next = p.select(1, C - 1);
    disp = (next - anchor) / static_cast<double>(C);
    anchor = next;
  }
  return NetOutput{out.narrow(1, 0, H).reshape({B, K, H, 2}), logits_from(memory)};
}

void NetImpl::set_rank_confidences(const std::vector<double>& q) {
  ModelConfig c = config_;
  c.rank_confidences = q;
  validate(c);
  config_ = c;
}

// ---------------------------------------------------------------- MTP and the raster CNN

MtpNetImpl::MtpNetImpl(const ModelConfig& c) : NetImpl(c) {
  backbone_ = register_module("backbone", Backbone(c.backbone));
  const std::int64_t in = backbone_->features() + static_cast<std::int64_t>(c.tokens()) * kStateSize;
  fc1_ = register_module("fc1", nn::Linear(in, c.mtp_hidden));
  fc2_ = register_module("fc2", nn::Linear(c.mtp_hidden, static_cast<std::int64_t>(c.modes) * (2 * c.future + 1)));
}

NetOutput MtpNetImpl::forward_infer(const Batch& b) {
  const std::int64_t B = b.size(), K = config_.modes, H = config_.future;
  if (!b.raster.defined()) throw PredictorError("this model needs rasters");
  const Tensor state = (b.history * state_scale_).flatten(1);
  Tensor h = torch::relu(fc1_->forward(torch::cat({backbone_->forward(b.raster), state}, 1)));
  h = apply_dropout(h, config_.dropout, is_training());
  const Tensor out = fc2_->forward(h);
  const Tensor traj = out.narrow(1, 0, K * H * 2).view({B, K, H, 2}).cumsum(2);
  return NetOutput{traj, out.narrow(1, K * H * 2, K)};
}

RasterCnnNetImpl::RasterCnnNetImpl(const ModelConfig& c) : NetImpl(c) {
  backbone_ = register_module("backbone", Backbone(c.backbone));
  fc_ = register_module("fc", nn::Linear(backbone_->features(), 2 * c.future));
}

NetOutput RasterCnnNetImpl::forward_infer(const Batch& b) {
  const std::int64_t B = b.size(), H = config_.future;
  if (!b.raster.defined()) throw PredictorError("this model needs rasters");
  const Tensor traj = fc_->forward(backbone_->forward(b.raster)).view({B, 1, H, 2}).cumsum(2);
  return NetOutput{traj, torch::zeros({B, 1})};
}

// ---------------------------------------------------------------- ensembles

EnsembleNetImpl::EnsembleNetImpl(const ModelConfig& c) : NetImpl(c) {
  ModelConfig one = c;
  one.ensemble = 1;
  for (int i = 0; i < c.ensemble; ++i)
    members_.push_back(register_module("member" + std::to_string(i), make_net(one)));
}

NetOutput EnsembleNetImpl::forward_train(const Batch&) {
  throw PredictorError("an ensemble is not trained as one: train its members, then join them with catf ensemble");
}

NetOutput EnsembleNetImpl::forward_hypotheses(const Batch& b) {
  std::vector<Tensor> traj, logp;
  const double share = std::log(static_cast<double>(members_.size()));
  for (const std::shared_ptr<NetImpl>& m : members_) {
    const NetOutput out = m->forward_hypotheses(b);
    traj.push_back(out.traj);
    logp.push_back(torch::log_softmax(out.logits, 1) - share);
  }
  return NetOutput{torch::cat(traj, 1), torch::cat(logp, 1)};
}

NetOutput EnsembleNetImpl::forward_infer(const Batch& b) {
  return select_modes_by_coverage(forward_hypotheses(b), config_.modes, coverage_options(b, config_));
}

std::shared_ptr<NetImpl> make_net(const ModelConfig& c) {
  validate(c);
  if (c.ensemble > 1) return std::make_shared<EnsembleNetImpl>(c);
  switch (c.kind) {
    case ModelKind::Catf:
    case ModelKind::CatfLinear:
    case ModelKind::Tf: return std::make_shared<TransformerNetImpl>(c);
    case ModelKind::Mtp: return std::make_shared<MtpNetImpl>(c);
    case ModelKind::RasterCnn: return std::make_shared<RasterCnnNetImpl>(c);
    case ModelKind::Trajectron: return std::make_shared<TrajectronNetImpl>(c);
    case ModelKind::ConstantVelocity: break;
  }
  throw PredictorError(std::string("no network for model kind ") + kind_name(c.kind));
}

std::string save_module(nn::Module& module) {
  torch::serialize::OutputArchive archive;
  module.save(archive);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

void load_module(nn::Module& module, const std::string& bytes, const std::string& name) {
  // libtorch replaces each tensor with the archive's, whatever its shape: check the shapes.
  struct Expected {
    std::string key;
    std::vector<std::int64_t> sizes;
    caffe2::TypeMeta dtype;
  };
  std::vector<Expected> shapes;
  for (const auto& p : module.named_parameters()) shapes.push_back({p.key(), p.value().sizes().vec(), p.value().dtype()});
  for (const auto& b : module.named_buffers()) shapes.push_back({b.key(), b.value().sizes().vec(), b.value().dtype()});
  try {
    torch::serialize::InputArchive archive;
    std::istringstream in(bytes);
    archive.load_from(in);
    module.load(archive);
  } catch (const c10::Error& e) {
    throw PredictorError(name + ": the weights do not fit the model's configuration: " + e.what_without_backtrace());
  }
  std::size_t i = 0;
  const auto check = [&](const std::string& key, const torch::Tensor& t, bool parameter) {
    if (i >= shapes.size() || shapes[i].key != key || shapes[i].sizes != t.sizes().vec())
      throw PredictorError(name + ": the weights do not fit the model's configuration (tensor '" + key + "')");
    // The archive's offsets and strides are the file's word: a tensor must lie inside its
    // storage, each element once, and hold finite numbers.
    if (t.dtype() != shapes[i].dtype || !t.has_storage() || !t.is_contiguous())
      throw PredictorError(name + ": tensor '" + key + "' is not a dense array of the model's type");
    ++i;
    const std::int64_t capacity = static_cast<std::int64_t>(t.storage().nbytes() / t.element_size());
    if (t.storage_offset() < 0 || t.storage_offset() > capacity || t.numel() > capacity - t.storage_offset())
      throw PredictorError(name + ": tensor '" + key + "' lies outside its storage");
    // Weights are finite; a buffer may hold -inf (an attention mask), never NaN.
    if (t.is_floating_point() && t.numel() > 0 &&
        !(parameter ? torch::isfinite(t) : torch::logical_not(torch::isnan(t))).all().item<bool>())
      throw PredictorError(name + ": tensor '" + key + (parameter ? "' holds a NaN or an infinity" : "' holds a NaN"));
  };
  for (const auto& p : module.named_parameters()) check(p.key(), p.value(), true);
  for (const auto& b : module.named_buffers()) check(b.key(), b.value(), false);
}

}  // namespace catf::predictor::internal
