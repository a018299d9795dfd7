// The operator's requests as lines of text (docs/sim.md, "The operator"): `place NAME`, `take`,
// `swap NAME`, `put-back`, `status`, one per line, each answered by one line of JSON
// {"ok": …, "verb": …, "message" | "refused" | "error": …, "status": {…}}. Anything else — an
// unknown verb, a missing or extra word, garbage, a line over kMaxRequestBytes — is answered with
// an "error" naming what was wrong; nothing in a request can make it throw.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "tools/sim/operator/hands.hpp"

namespace palpa::sim {

inline constexpr std::size_t kMaxRequestBytes = 1024;  // a request line, without its newline

// One request line (without its newline) → its answer line (without a newline).
std::string answer_request(OperatorHands& hands, std::string_view line);
// The answer to a line longer than kMaxRequestBytes (the server closes the connection after it).
std::string answer_overlong_request();

}  // namespace palpa::sim
