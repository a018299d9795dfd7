// `palpa-sim operator`: the operator's hands from a shell (docs/sim.md, "The operator"). Sends one
// request (place NAME, take, swap NAME, put-back, status) to a running palpa-sim's control socket,
// prints the answer and exits 0 when done, 1 when refused (the reason on stderr), 2 on an error
// (no such socket, a bad request, no answer).
#pragma once

namespace palpa::sim {

// argv[0] is "operator".
int operator_verb(int argc, char** argv);

}  // namespace palpa::sim
