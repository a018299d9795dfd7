// palpad's one loader of the configured recognition model (docs/recognition.md). The configuration
// only checks that recognition.model names a readable file; whether it is a model this palpa can
// load is asked here: by the run finisher (daemon/exploration/run_finisher.hpp), which loads it
// once at start, by `palpad --check-config` and by a SIGHUP reload (app.cpp), so that all three
// refuse a broken model alike.
#pragma once

#include <memory>

#include "config/config.hpp"
#include "estimation/recognition/recognizer.hpp"
#include "palpa/result.hpp"

namespace palpa::daemon {

// The model of `config`, or nullptr when none is configured. The error names the key:
// "recognition.model: PATH: model version 2, this palpa reads version 1 only".
Result<std::shared_ptr<const recognition::Recognizer>> load_recognition_model(
    const RecognitionConfig& config);

}  // namespace palpa::daemon
