// Training a model on precomputed features: Adam with a linear warm-up then inverse-square-root
// decay, dropout, the paper's losses (L_c: NLL of eq. 6; L_o: the feasibility part's signed
// distance hinge, a differentiable surrogate of eq. 7; L = L_c/s1^2 + L_o/s2^2 + log(s1+1) +
// log(s2+1), eq. 9, s learnable), validation each epoch, the best model kept, resumable.
//
// Files: `out` is the best model so far (what Predictor::load reads); `out`.resume holds the last
// finished epoch with the optimiser's state. Both are written atomically and carry a checksum.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "catf/feasibility/losses.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/config.h"
#include "catf/predictor/evaluate.h"
#include "catf/predictor/features.h"

namespace catf::predictor {

// One map's geometry for the losses and metrics. The SDF is only needed for the off-road loss.
struct TrainMap {
  const map::GridIndex* index = nullptr;
  const feasibility::SignedDistanceField* sdf = nullptr;
};

struct TrainData {
  Features train, val;         // with futures; map ids index `maps`
  // The training samples an epoch visits, before its shuffle: row indexes of `train`, a sample
  // as often as its weight (Corpus::features). Empty: every sample once.
  std::vector<std::size_t> train_visits;
  std::vector<TrainMap> maps;
  std::string description;     // what the data is, stored in the model file
};

struct TrainProgress {
  int epoch = 0, epochs = 0;       // 1-based current epoch
  std::size_t done = 0, total = 0; // samples of this epoch
  double loss = 0.0;               // running mean of this epoch
  double nll = 0.0, offroad = 0.0; // running means of L_c and L_o
  double samples_per_s = 0.0;
  double eta_s = 0.0;              // for the whole run
  bool epoch_end = false;          // validation just finished: `val` holds it
  Metrics val;
  bool improved = false;
};

struct EpochRecord {
  int epoch = 0;
  double train_loss = 0.0, train_nll = 0.0, train_offroad = 0.0, learning_rate = 0.0;
  double samples_per_s = 0.0, seconds = 0.0;
  Metrics val;
};

// One rank of a data-parallel group (torch.distributed's c10d with Gloo): world_size processes,
// here or on other machines, rank 0 serving the rendezvous at master_addr:master_port. The
// batch is global: every batch is cut into world_size x (copies per rank) shares, rank r taking
// shares r x copies.., so a run equals one process with world_size x copies copies (up to float
// summation order). Rank 0 validates, reports and writes the files; every rank starts from its
// weights (and, with resume, from the checkpoint it reads). A peer that does not connect or is
// lost ends every rank with a PredictorError within timeout_s.
struct DistributedOptions {
  int world_size = 1;  // 1: not distributed
  int rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  double timeout_s = 300.0;
  // The gradients are all-reduced in buckets of about this many MiB, each as soon as the backward
  // pass has made its gradients (one copy per rank); 0: in one buffer after the backward pass,
  // the default: on one 2-core machine the overlap was slower (docs/benchmarks.md), since each
  // rank's one core then also runs Gloo's thread and every bucket adds a collective's latency.
  double bucket_mb = 0.0;
};

struct TrainOptions {
  ModelConfig model;
  int epochs = 20;
  int batch = 0;               // 0: model.batch
  double learning_rate = 0.0;  // 0: model.learning_rate
  int warmup_epochs = -1;      // -1: model.warmup_epochs
  double clip_norm = 5.0;
  // Data-parallel copies of the network inside this process, each run by its own thread on its
  // share of every batch, their gradients summed before each optimiser step (1: none; 0: one per
  // libtorch thread set by set_threads, which then runs each copy on one thread). The updates
  // equal one network's on the whole batch up to float summation order, except that batch
  // normalisation (MobileNetV3 and ResNet backbones) sees each copy's share, and dropout draws
  // from one generator shared by the threads, so runs with dropout are not bitwise repeatable.
  int replicas = 0;
  std::uint64_t seed = 1;
  std::string out = "model.catf";
  bool resume = false;         // continue from out.resume (its configuration wins)
  // Fine-tuning: start from this model file's weights (e.g. pretrained on the synthetic town)
  // instead of a random initialisation; `model` must have its architecture. Empty: random.
  std::string init;
  std::string curves_png;      // empty: none
  double max_minutes = 0.0;    // stop after the epoch that passes this (0: no limit)
  std::size_t val_limit = 0;   // validate on at most this many samples (0: all)
  // Stop after this many optimiser steps in all (0: no limit); an epoch cut short by it counts
  // as done (validated, recorded, saved).
  std::int64_t max_steps = 0;
  DistributedOptions distributed;
  std::function<void(const TrainProgress&)> progress;  // called often; may be empty
  // Polled between batches; returning true stops after saving the last finished epoch.
  std::function<bool()> interrupted;
};

struct TrainReport {
  int epochs_run = 0, last_epoch = 0, best_epoch = 0;
  bool interrupted = false, resumed = false;
  double seconds = 0.0;
  // This run's training alone: optimiser steps, samples (over every rank) and seconds (without
  // validation, checkpoints and setting up).
  std::int64_t steps = 0;
  std::size_t train_samples = 0;
  double train_seconds = 0.0;
  // Distributed: this rank's seconds in the gradients' all-reduce after its backward pass (what
  // the buckets sent during it left to wait for, the slower rank included; 0 in one process).
  double allreduce_seconds = 0.0;
  int allreduce_buckets = 0;  // distributed: the gradients' buckets (0 in one process)
  // Distributed: the share of those buckets sent during the backward pass (0: none overlapped).
  double allreduce_overlapped = 0.0;
  std::size_t parameters = 0;
  Metrics best;
  std::vector<EpochRecord> history;  // every epoch so far (including ones before a resume)
  // {"epochs_run":..,..,"best":Metrics::json}, as a value into `out` or alone.
  void json(catf::json::Writer& out) const;
  std::string json() const;
};

TrainReport train(const TrainData& data, const TrainOptions& options);

// Draws loss and validation curves (one panel per series) into a PNG, atomically.
void write_training_curves(const std::vector<EpochRecord>& history, const std::string& path);

}  // namespace catf::predictor
