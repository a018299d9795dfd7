// palpactl recognize --model MODEL TRACE... [--json]: which object each trace explored, with the
// class probabilities, or "unknown" (interfaces.md, "Result of recognize"). Offline.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "estimation/recognition/from_estimate.hpp"
#include "estimation/recognition/recognition_json.hpp"
#include "estimation/recognition/recognizer.hpp"
#include "estimation/trace.hpp"
#include "tools/palpactl/command.hpp"

namespace {

namespace rec = palpa::recognition;
using nlohmann::json;

struct RecognizeOptions {
  std::string model;
  std::vector<std::string> traces;
};

std::string fixed(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

palpa::Result<rec::Recognition> recognize_trace(const rec::Recognizer& model,
                                                const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    return palpa::fail("cannot open");
  }
  auto trace = palpa::estimation::read_trace(in);
  if (!trace) {
    return palpa::fail(trace.error().message);
  }
  auto tf = rec::features_of_trace(*trace, path);
  auto r = rec::recognize_estimate(model, tf.estimate);
  if (!r) {
    return palpa::fail("cannot recognise: " + r.error().message);
  }
  return r;
}

void print_human(std::ostream& out, const std::string& path, const rec::Recognition& r) {
  out << path << ": ";
  if (r.unknown) {
    out << "unknown";
  } else {
    out << *r.label << " (p " << fixed(r.probability, 2) << ")";
  }
  out << "\n  forest:";
  for (const auto& c : r.candidates) {
    out << ' ' << c.label << ' ' << fixed(c.probability, 2);
  }
  out << "\n  nearest: ";
  if (r.nearest.empty()) {
    out << "none of the model's objects is comparable (rigid vs compliant)";
  } else {
    out << r.nearest << ", squared distance " << fixed(r.distance2, 1)
        << (r.distance2 > r.bound2 ? " > " : " <= ") << "bound " << fixed(r.bound2, 1);
  }
  out << '\n';
}

std::function<int()> setup(CLI::App& app, const palpactl::GlobalOptions& global) {
  auto o = std::make_shared<RecognizeOptions>();
  app.description("offline: recognise the object of each trace with a trained model");
  app.add_option("--model", o->model, "model file of 'palpactl model train'")->required();
  app.add_option("traces", o->traces, "palpa-trace v1 files")->required();
  return [o, &global]() -> int {
    auto model = rec::Recognizer::load(o->model);
    if (!model) {
      std::cerr << "palpactl recognize: " << model.error().message << '\n';
      return palpactl::kFailed;
    }
    int rc = palpactl::kOk;
    for (const auto& path : o->traces) {
      auto r = recognize_trace(*model, path);
      if (!r) {
        std::cerr << "palpactl recognize: " << path << ": " << r.error().message << '\n';
        if (global.json) {
          std::cout << json{{"trace", path}, {"error", r.error().message}}.dump() << '\n';
        }
        rc = palpactl::kFailed;
        continue;
      }
      if (global.json) {
        std::cout << rec::to_json(*r, path).dump() << '\n';
      } else {
        print_human(std::cout, path, *r);
      }
    }
    return rc;
  };
}

}  // namespace

PALPACTL_COMMAND("recognize", setup);
