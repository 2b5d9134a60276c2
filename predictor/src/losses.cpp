// The training losses (libtorch): eq. 6's NLL, the off-road surrogate's autograd function, MTP's
// and l5kit's regression losses, and eq. 9's weighting of them.
#include "losses.h"

#include "nn/trajectron_net.h"

namespace catf::predictor::internal {

using torch::Tensor;

Tensor nll_loss(const Tensor& traj, const Tensor& logits, const Tensor& gt, const Tensor& avail) {
  // Eq. 6 with unit variances: -log sum_k c_k exp(-1/2 sum_t avail_t |p_kt - g_t|^2), log-sum-exp.
  const Tensor err = ((traj - gt.unsqueeze(1)).pow(2).sum(-1) * avail.unsqueeze(1)).sum(-1);  // (B, K)
  return -(torch::log_softmax(logits, 1) - 0.5 * err).logsumexp(1);                          // (B)
}

namespace {

// The feasibility part's hinge relu(d + margin) on map-frame waypoints, d the signed distance to
// the drivable area; its gradient is the SDF's (bilinear, exact for the interpolant).
struct OffroadHinge : public torch::autograd::Function<OffroadHinge> {
  static Tensor forward(torch::autograd::AutogradContext* ctx, const Tensor& points,
                        const std::vector<const feasibility::SignedDistanceField*>* sdfs,
                        const std::vector<std::uint16_t>* map_id, double margin) {
    const Tensor p = points.contiguous();
    const std::int64_t B = p.size(0), M = p.size(1);
    Tensor value = torch::zeros({B, M});
    Tensor grad = torch::zeros({B, M, 2});
    const float* in = p.data_ptr<float>();
    float* v = value.data_ptr<float>();
    float* g = grad.data_ptr<float>();
    for (std::int64_t b = 0; b < B; ++b) {
      const std::uint16_t id = (*map_id)[static_cast<std::size_t>(b)];
      const feasibility::SignedDistanceField* sdf = id < sdfs->size() ? (*sdfs)[id] : nullptr;
      if (!sdf) continue;
      sdf->hinge(in + b * M * 2, static_cast<std::size_t>(M), static_cast<float>(margin), v + b * M, g + b * M * 2);
    }
    ctx->save_for_backward({grad});
    return value;
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad_out) {
    const Tensor grad = ctx->get_saved_variables()[0];
    return {grad * grad_out[0].unsqueeze(-1), Tensor(), Tensor(), Tensor()};
  }
};

}  // namespace

Tensor to_map_frame(const Tensor& traj, const Tensor& pose) {
  // traj (B, K, H, 2) agent frame -> (B, K*H, 2) map frame.
  const std::int64_t B = traj.size(0);
  const Tensor c = pose.select(1, 2).cos().view({B, 1, 1}), s = pose.select(1, 2).sin().view({B, 1, 1});
  const Tensor x = traj.select(-1, 0).reshape({B, -1, 1}), y = traj.select(-1, 1).reshape({B, -1, 1});
  const Tensor px = pose.select(1, 0).view({B, 1, 1}), py = pose.select(1, 1).view({B, 1, 1});
  return torch::cat({px + c * x - s * y, py + s * x + c * y}, 2);
}

namespace {

// 1 for the waypoints of traj (B, K, H, 2) that count for L_o, 0 for those within `radius` of an
// observed position of history (B, T, 7; x, y first, observed last), both in the agent frame.
Tensor outside_own_place(const Tensor& traj, const Tensor& history, double radius) {
  const std::int64_t B = traj.size(0), T = history.size(1);
  const Tensor wp = traj.detach().reshape({B, -1, 1, 2});                       // (B, KH, 1, 2)
  const Tensor own = history.narrow(2, 0, 2).view({B, 1, T, 2});                // (B, 1, T, 2)
  const Tensor observed = history.select(2, kStateSize - 1).gt(0.5).view({B, 1, T});
  const Tensor near = (wp - own).pow(2).sum(-1).lt(radius * radius).logical_and(observed).any(2);  // (B, KH)
  return near.logical_not().to(traj.scalar_type());
}

}  // namespace

Tensor offroad_surrogate(const Tensor& traj, const Tensor& pose, const std::vector<std::uint16_t>& map_id,
                         const std::vector<const feasibility::SignedDistanceField*>& sdfs, double margin,
                         const Tensor& history, double own_radius) {
  const Tensor pts = to_map_frame(traj, pose);
  Tensor hinge = OffroadHinge::apply(pts, &sdfs, &map_id, margin);  // (B, KH)
  if (own_radius > 0.0 && history.defined()) hinge = hinge * outside_own_place(traj, history, own_radius);
  return hinge.mean(1);  // (B)
}

Tensor mtp_loss(const Tensor& traj, const Tensor& logits, const Tensor& gt, const Tensor& avail) {
  // Cui et al.: the mode closest to the truth (here by average displacement) is regressed
  // (smooth L1) and classified (cross-entropy); the other modes get no regression gradient.
  const Tensor d = ((traj - gt.unsqueeze(1)).pow(2).sum(-1) + 1e-9).sqrt();                     // (B, K, H)
  const Tensor ade = (d * avail.unsqueeze(1)).sum(-1) / avail.sum(-1, true).clamp_min(1.0);    // (B, K)
  const Tensor best = ade.argmin(1).detach();                                                   // (B)
  const std::int64_t B = traj.size(0), H = traj.size(2);
  const Tensor chosen = traj.gather(1, best.view({B, 1, 1, 1}).expand({B, 1, H, 2})).squeeze(1);  // (B, H, 2)
  const Tensor reg = (torch::smooth_l1_loss(chosen, gt, at::Reduction::None).sum(-1) * avail).sum(-1) /
                     avail.sum(-1).clamp_min(1.0);
  const Tensor cls = torch::nll_loss(torch::log_softmax(logits, 1), best, {}, at::Reduction::None);
  return reg + cls;  // (B)
}

Tensor mse_loss(const Tensor& traj, const Tensor& gt, const Tensor& avail) {
  // l5kit's baseline: the mean squared error over the available coordinates.
  const Tensor e = (traj.squeeze(1) - gt).pow(2).sum(-1) * avail;  // (B, H)
  return e.sum(-1) / (2.0 * avail.sum(-1).clamp_min(1.0));
}

LossTerms compute_loss(NetImpl& net, const Batch& b, const std::vector<const feasibility::SignedDistanceField*>& sdfs) {
  const ModelConfig& c = net.config();
  LossTerms t;
  if (c.kind == ModelKind::Trajectron) {  // its ELBO needs more than the outputs
    t.nll = dynamic_cast<TrajectronNetImpl&>(net).elbo_loss(b).mean();
    t.total = t.nll;
    return t;
  }
  const NetOutput out = net.forward_train(b);
  if (c.kind == ModelKind::Mtp) {
    t.nll = mtp_loss(out.traj, out.logits, b.future, b.future_avail).mean();
    t.total = t.nll;
  } else if (c.kind == ModelKind::RasterCnn) {
    t.nll = mse_loss(out.traj, b.future, b.future_avail).mean();
    t.total = t.nll;
  } else {
    t.nll = nll_loss(out.traj, out.logits, b.future, b.future_avail).mean();
    if (c.offroad_loss)
      t.offroad = offroad_surrogate(out.traj, b.pose, b.map_id, sdfs, c.offroad_margin, b.history, c.offroad_own_radius).mean();
    if (c.offroad_weight > 0.0) {  // fixed: L = L_c + w L_o
      t.total = c.offroad_loss ? t.nll + c.offroad_weight * t.offroad : t.nll;
      return t;
    }
    // Eq. 9: L = L_c / s1^2 + L_o / s2^2 + log(s1 + 1) + log(s2 + 1), s = exp(log_sigma).
    const Tensor s = net.log_sigma;
    t.total = t.nll * torch::exp(-2.0 * s[0]) + torch::log1p(torch::exp(s[0]));
    if (c.offroad_loss) t.total = t.total + t.offroad * torch::exp(-2.0 * s[1]) + torch::log1p(torch::exp(s[1]));
  }
  return t;
}

}  // namespace catf::predictor::internal
