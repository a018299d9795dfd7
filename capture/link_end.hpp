// Where a device's link ended, for the capture (docs/capture.md, "The end of a link"): the WSG 50's
// transport tells it through ByteTransport::set_end_tap, a fingertip's lock-step session through
// tactile::LockstepSession::set_end_tap, both as the error that ended a read or write. The cell
// turns it into a LinkEnd for the recorder (Recorder::record_end), and a replay ends the stream at
// that point.
#pragma once

#include "capture/format.hpp"
#include "palpa/asio.hpp"

namespace palpa::capture {

// End of file: kClosed (the device closed its end, a tty hang-up); any other failure: kReset;
// operation_aborted (palpad's own cancel or close) and success: kNone.
LinkEnd link_end_of(const error_code& ec);

}  // namespace palpa::capture
