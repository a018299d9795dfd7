// For store_crash_test: opens the store, begins a run and appends samples t = 0.001·i forever,
// printing "committed RUN N" after every flush so the test knows which samples must survive.
#include <cstdio>
#include <cstdlib>

#include "store/store.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: store_crash_writer DATABASE\n");
    return 2;
  }
  palpa::store::StoreOptions options;
  options.batch_period = std::chrono::milliseconds(5);
  options.batch_rows = 64;
  auto store = palpa::store::Store::open(argv[1], options);
  if (!store) {
    std::fprintf(stderr, "%s\n", store.error().message.c_str());
    return 1;
  }
  palpa::store::RunStart start;
  start.label = "crash";
  start.configuration = "crash test";
  auto run = (*store)->begin_run(start);
  if (!run) {
    std::fprintf(stderr, "%s\n", run.error().message.c_str());
    return 1;
  }
  palpa::estimation::Sample s;
  s.phase = palpa::estimation::Phase::kContact;
  s.width = 0.05;
  for (long i = 0;; ++i) {
    s.t = 0.001 * static_cast<double>(i);
    s.f1(0) = static_cast<double>(i);
    while (!(*store)->append_sample(*run, s)) {
      (void)(*store)->flush();
    }
    if (i % 50 == 49) {
      if (auto st = (*store)->flush(); !st) {
        std::fprintf(stderr, "%s\n", st.error().message.c_str());
        return 1;
      }
      std::printf("committed %lld %ld\n", static_cast<long long>(*run), i + 1);
      std::fflush(stdout);
    }
  }
}
