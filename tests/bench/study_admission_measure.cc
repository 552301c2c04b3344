// Copyright 2026 The hevsize Authors.
//
// The cost of a study's optimal Latin hypercube against the server's
// estimate (server/evaluation/request_pricing.h PriceStudySpec): for each
// DOE size n (8 free variables, the default LhsOptions) a child process
// runs OptimalLatinHypercube(n, 8, 1) and reports its wall time and peak
// RSS, next to the estimated bytes and seconds. Also the in-memory size of
// one evaluation record (kStudyRecordBytes). The figures are in
// docs/benchmarks/study-admission.md.
//
//   build/tests/study_admission_measure [n ...]      (default: 1000 5000 10000 20000)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "engine/design/latin_hypercube.h"
#include "engine/design/study.h"
#include "engine/design/study_spec.h"
#include "server/evaluation/request_pricing.h"

int main(int argc, char** argv) {
  std::vector<int> sizes;
  for (int i = 1; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
  if (sizes.empty()) sizes = {1000, 5000, 10000, 20000};
  std::printf("sizeof EvaluationRecord %zu B, ConstraintCheck %zu B, DpOutcome %zu B, CycleFuel %zu B\n",
              sizeof(hevsize::engine::EvaluationRecord), sizeof(hevsize::engine::ConstraintCheck),
              sizeof(hevsize::engine::DpOutcome), sizeof(hevsize::engine::CycleFuel));
  std::printf("%8s %14s %14s %12s %12s\n", "n", "estimate MiB", "peak RSS MiB", "estimate s", "measured s");
  for (int n : sizes) {
    hevsize::engine::StudySpec spec;
    spec.doe_size = n;
    const hevsize::server::StudyPrice price = hevsize::server::PriceStudySpec(spec, 0);
    int pipe_fd[2];
    if (pipe(pipe_fd) != 0) return 1;
    const pid_t child = fork();
    if (child == 0) {
      close(pipe_fd[0]);
      const auto t0 = std::chrono::steady_clock::now();
      const Eigen::MatrixXd lhs = hevsize::engine::OptimalLatinHypercube(n, 8, 1, spec.lhs);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      rusage u{};
      getrusage(RUSAGE_SELF, &u);
      const double out[2] = {s, u.ru_maxrss / 1024.0 + 0 * lhs(0, 0)};
      if (write(pipe_fd[1], out, sizeof out) != sizeof out) _exit(1);
      _exit(0);
    }
    close(pipe_fd[1]);
    double got[2] = {0, 0};
    const bool read_ok = read(pipe_fd[0], got, sizeof got) == sizeof got;
    close(pipe_fd[0]);
    int status = 0;
    waitpid(child, &status, 0);
    if (!read_ok) {
      std::printf("%8d  the child failed (status %d)\n", n, status);
      continue;
    }
    std::printf("%8d %14.0f %14.0f %12.2f %12.2f\n", n, price.lhs_bytes / (1024.0 * 1024), got[1], price.lhs_seconds,
                got[0]);
    std::fflush(stdout);
  }
  return 0;
}
