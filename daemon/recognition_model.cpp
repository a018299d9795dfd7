// The configured recognition model, loaded (recognition_model.hpp).
#include "daemon/recognition_model.hpp"

#include <utility>

namespace palpa::daemon {

Result<std::shared_ptr<const recognition::Recognizer>> load_recognition_model(
    const RecognitionConfig& config) {
  if (!config.model) {
    return std::shared_ptr<const recognition::Recognizer>();
  }
  auto model = recognition::Recognizer::load(config.model->string());
  if (!model) {
    return fail("recognition.model: " + model.error().message);
  }
  return std::shared_ptr<const recognition::Recognizer>(
      std::make_shared<const recognition::Recognizer>(std::move(*model)));
}

}  // namespace palpa::daemon
