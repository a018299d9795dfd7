// The run answer (daemon/exploration/run_result.cpp): the stored configuration named by its
// SHA-256, null when the store holds none.
#include "daemon/exploration/run_result.hpp"

#include <gtest/gtest.h>

namespace palpa::daemon {
namespace {

TEST(RunResult, NamesTheStoredConfigurationByItsSha256) {
  store::RunInfo run;
  run.id = 3;
  run.configuration = "abc";
  const auto out = run_result_json(run, nlohmann::json::object());
  EXPECT_EQ(out.at("configuration_digest"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  run.configuration.clear();
  EXPECT_TRUE(run_result_json(run, nlohmann::json::object()).at("configuration_digest").is_null());
}

}  // namespace
}  // namespace palpa::daemon
