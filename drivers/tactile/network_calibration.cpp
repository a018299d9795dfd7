#include "drivers/tactile/network_calibration.hpp"

#include "drivers/tactile/number_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace palpa::tactile {
namespace {

const char* kind_name(LayerKind kind) {
  switch (kind) {
    case LayerKind::kPca:
      return "pca";
    case LayerKind::kMapMinMax:
      return "map-min-max";
    case LayerKind::kMapMinMaxReverse:
      return "map-min-max reverse";
    case LayerKind::kFullyConnected:
      return "fully connected";
  }
  return "?";
}

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

// The record-level checks shared by the file reader and hand-built layers. `where(i)` names record
// i.
template <class Where>
Status validate(const std::vector<NetworkLayer>& layers, const std::string& name, Where where) {
  if (layers.empty()) {
    return fail(name + ": no layer before the end marker (code 0)");
  }
  if (layers.size() > static_cast<std::size_t>(NetworkCalibration::kMaxLayers)) {
    return fail(name + ": more than " + std::to_string(NetworkCalibration::kMaxLayers) + " layers");
  }
  int previous = static_cast<int>(kTaxelCount);
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const NetworkLayer& l = layers[i];
    const std::string at = where(i);
    if (l.inputs < 1 || l.inputs > NetworkCalibration::kMaxLayerWidth || l.outputs < 1 ||
        l.outputs > NetworkCalibration::kMaxLayerWidth) {
      return fail(at + ": sizes out of range 1.." +
                  std::to_string(NetworkCalibration::kMaxLayerWidth));
    }
    if (l.inputs != previous) {
      if (i == 0) {
        return fail(at + ": " + std::to_string(l.inputs) +
                    " inputs, the network input is 25 taxels");
      }
      return fail(at + ": " + std::to_string(l.inputs) + " inputs do not match the " +
                  std::to_string(previous) + " outputs of record " + std::to_string(i));
    }
    const auto n_in = static_cast<std::size_t>(l.inputs);
    const auto n_out = static_cast<std::size_t>(l.outputs);
    std::size_t want_a = 0, want_b = 0, want_m = 0;
    switch (l.kind) {
      case LayerKind::kPca:
        want_a = n_in;
        want_m = n_in * n_out;
        break;
      case LayerKind::kMapMinMax:
      case LayerKind::kMapMinMaxReverse:
        if (l.inputs != l.outputs) {
          return fail(at + ": map-min-max must have as many outputs as inputs");
        }
        want_a = n_in;
        want_b = n_in;
        break;
      case LayerKind::kFullyConnected:
        if (l.activation != Activation::kTansig && l.activation != Activation::kLinear) {
          return fail(at + ": unknown activation");
        }
        want_a = n_out;
        want_m = n_in * n_out;
        break;
      default:
        return fail(at + ": unknown layer kind");
    }
    if (l.a.size() != want_a || l.b.size() != want_b || l.m.size() != want_m) {
      return fail(at + ": parameter count does not match the sizes");
    }
    for (const auto* v : {&l.a, &l.b, &l.m}) {
      for (double x : *v) {
        if (!std::isfinite(x)) {
          return fail(at + ": parameter not finite");
        }
      }
    }
    if (l.kind == LayerKind::kMapMinMax || l.kind == LayerKind::kMapMinMaxReverse) {
      for (std::size_t k = 0; k < n_in; ++k) {
        if (!(l.b[k] > l.a[k])) {
          return fail(at + ": element " + std::to_string(k + 1) + ": max " + number_text(l.b[k]) +
                      " not above min " + number_text(l.a[k]));
        }
      }
    }
    previous = l.outputs;
  }
  if (previous != 6) {
    return fail(name + ": the network ends with " + std::to_string(previous) +
                " outputs, expected 6 (Fx Fy Fz Mx My Mz)");
  }
  return {};
}

class Reader {
 public:
  Reader(std::string_view text, const std::string& name) : in_(text), name_(name) {}

  Result<std::vector<NetworkLayer>> read(std::vector<std::size_t>& lines) {
    std::vector<NetworkLayer> layers;
    for (;;) {
      ++record_;
      kind_ = nullptr;
      double code = 0.0;
      const auto status = in_.next(code);
      line_ = in_.line();
      if (status == detail::NumberReader::Status::kEnd) {
        return fail(name_ + ": record " + std::to_string(record_) +
                    ": file ends before the end marker (code 0)");
      }
      if (status != detail::NumberReader::Status::kOk || code != std::floor(code)) {
        return fail(here() + ": layer code " + detail::quote_token(in_.token()) +
                    " is not a whole number");
      }
      if (code == 0.0) {
        break;
      }
      if (code < 1.0 || code > 4.0) {
        return fail(here() + ": unknown layer code " + number_text(code));
      }
      if (layers.size() == static_cast<std::size_t>(NetworkCalibration::kMaxLayers)) {
        return fail(here() + ": more than " + std::to_string(NetworkCalibration::kMaxLayers) +
                    " layers");
      }
      NetworkLayer layer;
      layer.kind = static_cast<LayerKind>(static_cast<int>(code));
      kind_ = kind_name(layer.kind);
      Status s = read_layer(layer);
      if (!s) {
        return fail(s.error());
      }
      layers.push_back(std::move(layer));
      lines.push_back(line_);
    }
    if (!in_.at_end()) {
      double ignored = 0.0;
      (void)in_.next(ignored);
      return fail(name_ + ": line " + std::to_string(in_.line()) +
                  ": data after the end marker (code 0)");
    }
    return layers;
  }

 private:
  std::string here() const {
    std::string s = name_ + ": record " + std::to_string(record_) + " (";
    if (kind_ != nullptr) {
      s += kind_;
      s += ", ";
    }
    return s + "line " + std::to_string(line_) + ")";
  }

  Result<int> whole(const char* field, int lo, int hi) {
    double v = 0.0;
    const auto status = in_.next(v);
    if (status == detail::NumberReader::Status::kEnd) {
      return fail(here() + ": " + field + ": file ends inside the record");
    }
    if (status != detail::NumberReader::Status::kOk || v != std::floor(v)) {
      return fail(here() + ": " + field + " " + detail::quote_token(in_.token()) +
                  " is not a whole number");
    }
    if (v < lo || v > hi) {
      return fail(here() + ": " + field + " " + number_text(v) + " out of range " +
                  std::to_string(lo) + ".." + std::to_string(hi));
    }
    return static_cast<int>(v);
  }

  Status values(const char* field, std::size_t count, std::vector<double>& out) {
    // Grown as numbers arrive: a size near the limit in a short file costs nothing.
    out.clear();
    out.reserve(std::min<std::size_t>(count, 4096));
    for (std::size_t i = 0; i < count; ++i) {
      double v = 0.0;
      const auto status = in_.next(v);
      if (status == detail::NumberReader::Status::kOk) {
        out.push_back(v);
        continue;
      }
      const std::string at = here() + ": " + field + ": value " + std::to_string(i + 1) + " of " +
                             std::to_string(count);
      if (status == detail::NumberReader::Status::kEnd) {
        return fail(at + ": file ends inside the record");
      }
      const std::string line = " (line " + std::to_string(in_.line()) + ")";
      if (status == detail::NumberReader::Status::kNotFinite) {
        return fail(at + line + ": not a finite number " + detail::quote_token(in_.token()));
      }
      return fail(at + line + ": not a number " + detail::quote_token(in_.token()));
    }
    return {};
  }

  Status read_layer(NetworkLayer& l) {
    constexpr int kMax = NetworkCalibration::kMaxLayerWidth;
    const auto size_of = [](int n) { return static_cast<std::size_t>(n); };
    switch (l.kind) {
      case LayerKind::kPca: {
        auto n_in = whole("nIn", 1, kMax);
        if (!n_in) {
          return fail(n_in.error());
        }
        auto n_out = whole("nOut", 1, kMax);
        if (!n_out) {
          return fail(n_out.error());
        }
        l.inputs = *n_in;
        l.outputs = *n_out;
        if (Status s = values("mean", size_of(l.inputs), l.a); !s) {
          return s;
        }
        return values("U", size_of(l.inputs) * size_of(l.outputs), l.m);
      }
      case LayerKind::kMapMinMax:
      case LayerKind::kMapMinMaxReverse: {
        auto n = whole("n", 1, kMax);
        if (!n) {
          return fail(n.error());
        }
        l.inputs = l.outputs = *n;
        if (Status s = values("min", size_of(l.inputs), l.a); !s) {
          return s;
        }
        return values("max", size_of(l.inputs), l.b);
      }
      case LayerKind::kFullyConnected: {
        auto n_in = whole("nIn", 1, kMax);
        if (!n_in) {
          return fail(n_in.error());
        }
        auto n_neurons = whole("nNeurons", 1, kMax);
        if (!n_neurons) {
          return fail(n_neurons.error());
        }
        auto act = whole("activation", 1, 2);
        if (!act) {
          return fail(act.error());
        }
        l.inputs = *n_in;
        l.outputs = *n_neurons;
        l.activation = static_cast<Activation>(*act);
        if (Status s = values("W", size_of(l.inputs) * size_of(l.outputs), l.m); !s) {
          return s;
        }
        return values("b", size_of(l.outputs), l.a);
      }
    }
    return fail(here() + ": unknown layer kind");
  }

  detail::NumberReader in_;
  const std::string& name_;
  int record_ = 0;
  std::size_t line_ = 1;
  const char* kind_ = nullptr;
};

}  // namespace

NetworkCalibration::NetworkCalibration(std::vector<NetworkLayer> layers)
    : layers_(std::move(layers)) {
  std::size_t widest = kTaxelCount;
  scale_.resize(layers_.size());
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    const NetworkLayer& l = layers_[i];
    widest =
        std::max({widest, static_cast<std::size_t>(l.inputs), static_cast<std::size_t>(l.outputs)});
    if (l.kind == LayerKind::kMapMinMax || l.kind == LayerKind::kMapMinMaxReverse) {
      scale_[i].resize(l.a.size());
      for (std::size_t k = 0; k < l.a.size(); ++k) {
        const double range = l.b[k] - l.a[k];
        scale_[i][k] = l.kind == LayerKind::kMapMinMax ? 2.0 / range : range / 2.0;
      }
    }
  }
  buf_a_.assign(widest, 0.0);
  buf_b_.assign(widest, 0.0);
}

Result<NetworkCalibration> NetworkCalibration::parse(std::string_view text,
                                                     const std::string& name) {
  std::vector<std::size_t> lines;
  Reader reader(text, name);
  auto layers = reader.read(lines);
  if (!layers) {
    return fail(layers.error());
  }
  Status s = validate(*layers, name, [&](std::size_t i) {
    return name + ": record " + std::to_string(i + 1) + " (" + kind_name((*layers)[i].kind) +
           ", line " + std::to_string(lines[i]) + ")";
  });
  if (!s) {
    return fail(s.error());
  }
  return NetworkCalibration(std::move(layers).value());
}

Result<NetworkCalibration> NetworkCalibration::from_layers(std::vector<NetworkLayer> layers,
                                                           const std::string& name) {
  Status s = validate(layers, name, [&](std::size_t i) {
    return name + ": layer " + std::to_string(i + 1) + " (" + kind_name(layers[i].kind) + ")";
  });
  if (!s) {
    return fail(s.error());
  }
  return NetworkCalibration(std::move(layers));
}

void NetworkCalibration::evaluate(const Volts& debiased, Wrench& wrench) const noexcept {
  double* x = buf_a_.data();
  double* y = buf_b_.data();
  for (std::size_t k = 0; k < kTaxelCount; ++k) {
    x[k] = debiased(static_cast<Eigen::Index>(k));
  }
  for (std::size_t li = 0; li < layers_.size(); ++li) {
    const NetworkLayer& l = layers_[li];
    const auto n_in = static_cast<std::size_t>(l.inputs);
    const auto n_out = static_cast<std::size_t>(l.outputs);
    switch (l.kind) {
      case LayerKind::kPca:
        for (std::size_t j = 0; j < n_out; ++j) {
          y[j] = 0.0;
        }
        for (std::size_t i = 0; i < n_in; ++i) {
          const double centred = x[i] - l.a[i];
          const double* u_row = &l.m[i * n_out];
          for (std::size_t j = 0; j < n_out; ++j) {
            y[j] += u_row[j] * centred;
          }
        }
        break;
      case LayerKind::kMapMinMax:
        for (std::size_t i = 0; i < n_in; ++i) {
          y[i] = scale_[li][i] * (x[i] - l.a[i]) - 1.0;
        }
        break;
      case LayerKind::kMapMinMaxReverse:
        for (std::size_t i = 0; i < n_in; ++i) {
          y[i] = scale_[li][i] * (x[i] + 1.0) + l.a[i];
        }
        break;
      case LayerKind::kFullyConnected:
        for (std::size_t j = 0; j < n_out; ++j) {
          const double* w_row = &l.m[j * n_in];
          double z = l.a[j];
          for (std::size_t i = 0; i < n_in; ++i) {
            z += w_row[i] * x[i];
          }
          // tansig(z) = 2/(1 + e^(−2z)) − 1 is tanh(z); tanh does not overflow for large |z|.
          y[j] = l.activation == Activation::kTansig ? std::tanh(z) : z;
        }
        break;
    }
    std::swap(x, y);
  }
  for (int k = 0; k < 6; ++k) {
    wrench(k) = x[k];
  }
}

std::string NetworkCalibration::format(const std::vector<NetworkLayer>& layers) {
  std::string out;
  char number[32];
  const auto put = [&](double v) {
    std::snprintf(number, sizeof number, "%.10E\n", v);
    out += number;
  };
  for (const NetworkLayer& l : layers) {
    put(static_cast<double>(static_cast<int>(l.kind)));
    switch (l.kind) {
      case LayerKind::kPca:
        put(l.inputs);
        put(l.outputs);
        for (double v : l.a) {
          put(v);
        }
        for (double v : l.m) {
          put(v);
        }
        break;
      case LayerKind::kMapMinMax:
      case LayerKind::kMapMinMaxReverse:
        put(l.inputs);
        for (double v : l.a) {
          put(v);
        }
        for (double v : l.b) {
          put(v);
        }
        break;
      case LayerKind::kFullyConnected:
        put(l.inputs);
        put(l.outputs);
        put(static_cast<double>(static_cast<int>(l.activation)));
        for (double v : l.m) {
          put(v);
        }
        for (double v : l.a) {
          put(v);
        }
        break;
    }
  }
  put(0.0);
  return out;
}

}  // namespace palpa::tactile
