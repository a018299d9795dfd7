// The neural-network calibration file `NET_FILE.txt` (protocols.md §2.7, SLL V2 `ANN_File_Reader`):
// whitespace-separated ASCII reals, a sequence of layer records ended by code 0.
//
//   1 PCA              nIn nOut mean[nIn] U[nIn×nOut] (row-major)   y = Uᵀ (x − mean)
//   2 MapMinMax        n min[n] max[n]                              y = 2 (x − min)/(max − min) − 1
//   3 MapMinMax rev.   n min[n] max[n]                              y = (max − min)/2 · (x + 1) +
//   min 4 Fully connected  nIn nNeurons act W[nNeurons×nIn] b[nNeurons] y = f(W x + b), act 1
//   tansig, 2 linear 0 end
//
// Validated on load: codes, activations and sizes are whole numbers in range (a size above
// kMaxLayerWidth is refused before anything is allocated), every number is finite, max > min,
// the sizes chain from 25 inputs to 6 outputs, the end marker is present and nothing follows it.
// Errors name the file, the record and the field: "NET_FILE.txt: record 2 (fully connected, line
// 4): weights: value 13 of 150: not a finite number 'inf'".
#pragma once

#include "drivers/tactile/calibration.hpp"

#include <vector>

namespace palpa::tactile {

enum class LayerKind { kPca = 1, kMapMinMax = 2, kMapMinMaxReverse = 3, kFullyConnected = 4 };
enum class Activation { kTansig = 1, kLinear = 2 };

struct NetworkLayer {
  LayerKind kind = LayerKind::kFullyConnected;
  int inputs = 0;
  int outputs = 0;
  Activation activation = Activation::kLinear;  // fully connected only
  // PCA: a = mean[nIn], m = U[nIn×nOut] row-major. MapMinMax (both): a = min, b = max.
  // Fully connected: m = W[nNeurons×nIn] row-major, a = bias[nNeurons].
  std::vector<double> a;
  std::vector<double> b;
  std::vector<double> m;
};

class NetworkCalibration final : public Calibration {
 public:
  static constexpr int kMaxLayerWidth = 1024;
  static constexpr int kMaxLayers = 64;

  static Result<NetworkCalibration> parse(std::string_view text, const std::string& name);
  // Validates hand-built layers as parse() does (sizes chain 25 → … → 6, finite, max > min).
  static Result<NetworkCalibration> from_layers(std::vector<NetworkLayer> layers,
                                                const std::string& name);

  void evaluate(const Volts& debiased, Wrench& wrench) const noexcept override;
  std::string_view kind() const noexcept override { return "network"; }
  const std::vector<NetworkLayer>& layers() const noexcept { return layers_; }

  // The file text (%.10E), as parse() reads it.
  static std::string format(const std::vector<NetworkLayer>& layers);

 private:
  explicit NetworkCalibration(std::vector<NetworkLayer> layers);
  std::vector<NetworkLayer> layers_;
  // Precomputed per-layer factors (MapMinMax: 2/(max − min) or (max − min)/2).
  std::vector<std::vector<double>> scale_;
  // Ping-pong buffers sized at load so that evaluate() allocates nothing. evaluate() is const but
  // writes them: one NetworkCalibration per finger, used from one thread.
  mutable std::vector<double> buf_a_;
  mutable std::vector<double> buf_b_;
};

}  // namespace palpa::tactile
