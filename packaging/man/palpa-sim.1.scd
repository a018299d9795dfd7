palpa-sim(1)

; The man page of palpa-sim, in scdoc (cmake/Packaging.cmake turns it into troff). Keep it true to
; `palpa-sim --help` (tools/sim/main.cpp) and docs/sim.md; tests/packaging/check_man.sh checks
; that every option of --help is here.

# NAME

palpa-sim - the simulated palpa cell: KUKA FRI controller, WSG 50 and two fingertips on loopback

# SYNOPSIS

*palpa-sim* *--catalog* _FILE_ *--object* _NAME_ [*--seed* _N_] [*--speed* _X_] [*--lockstep* [*--start-with-devices*]] [*--runtime-dir* _DIR_] [*--config* _FILE_] [*--fri-endpoint* _MODE_] [*--fri-port* _P_] [*--gripper-transport* _LINK_] [*--finger-transport* _LINK_] [*--control* _PATH_]

*palpa-sim* *--catalog* _FILE_ *--object* _NAME_ [*--seed* _N_] *--record-trace* _FILE_ [*--poses* *palpa*|*thesis*]

*palpa-sim operator* (*--control* _PATH_ | *--runtime-dir* _DIR_) [*--json*] *place* _NAME_ | *take* | *swap* _NAME_ | *put-back* | *status*

# DESCRIPTION

*palpa-sim* puts one physical world (an arm, a gripper, an object from the catalog between its
fingers, the contact, the slide friction and the sensors' effects) behind emulators of the three
devices palpad talks to, so that *palpad*(8) drives it over the real wire protocols and cannot tell
it from the cell. Everything listens on loopback, on ports the system chooses: any number of
simulators with different runtime folders run side by side.

The FRI controller binds 127.0.0.2 with the client's port number and sends to 127.0.0.1, as the
real controller sends from its own address. The WSG 50 listens on TCP (and, as asked, on UDP or on
a pseudo-terminal standing in for its serial line, _DIR/gripper.pty_); each fingertip on a
pseudo-terminal (_DIR/NAME.pty_ links to it) and on TCP, or on the gripper's finger ports, read
through the gripper's script.

Once every endpoint listens, palpa-sim writes _DIR/palpad.yaml_ (a configuration palpad can run
with as it is), _DIR/truth.json_ (the simulated object's properties) and _DIR/endpoints.json_, then
prints *palpa-sim ready:* _DIR_ on stdout. *palpa-sim ... --runtime-dir* _D_ *&*
*palpad --config* _D/palpad.yaml_ is a working cell.

The operator's hands take requests on a control socket (see OPERATOR): they place a catalog object
between the open fingers, take it away, swap it, and put a fallen object back. *--object* is the
object present at start.

# OPTIONS

*--catalog* _FILE_
	The object catalog; required. The package installs _/usr/share/palpa/catalog.yaml_.

*--object* _NAME_
	The catalog object between the fingers; required. An unknown name lists the known ones.

*--seed* _N_
	Seed of everything random in the world (default 1): the same seed gives the same world.

*--speed* _X_
	World time per wall time, 0 < _X_ ≤ 1000 (default 1, real time); every emulator follows.
	With *--lockstep*, the most world time per wall time.

*--lockstep*
	Lockstep time: the world moves one FRI send period per monitoring message, and the next message
	goes out as soon as the client answered the previous one (an answer missing for 1 s of wall
	time is missed). The world runs as fast as palpad answers, or with *--speed* _X_ at most _X_
	times as fast as real time (for a test whose actions are timed on the wall clock).

*--start-with-devices*
	With *--lockstep*: the world's first tick waits until the FRI client has set the gripper homing,
	asked each fingertip for a frame, and then been quiet on the gripper link for 50 ms (a whole
	cell's client, as palpad), so that the world starts at the same point of its start-up every
	time.

*--runtime-dir* _DIR_
	The folder for _endpoints.json_, _palpad.yaml_, the socket, the store and the captures;
	created if missing. Default: a fresh _palpa-sim.XXXXXX_ under *$XDG_RUNTIME_DIR*, or _/tmp_.

*--config* _FILE_
	The palpad configuration the simulator starts from (send period, framing, the fingertips'
	calibration files, the explorer's settings). Default: _/usr/share/palpa/sim.yaml_ for the
	installed palpa-sim (the _sim.yaml_ of the data folder beside its bin folder), the source tree's
	_config/sim.yaml_ for a palpa-sim run from its build folder.

*--record-trace* _FILE_
	Serve nothing: run a scripted exploration of the world, write it to _FILE_ as a palpa-trace v1
	file (for *palpactl estimate*) and the truth beside it (_FILE_'s _.jsonl_ replaced by
	_.truth.json_), and exit.

*--poses* *palpa*|*thesis*
	With *--record-trace* only: the rotate poses of the recorded exploration. *palpa* (the
	default): the start pose, 40° about grasp x, ±40° about the grasp line and 20° about grasp x.
	*thesis*: the source thesis's 0, 2.5, 5, 7.5 and 10° about sensor x, the explorations on
	which *palpactl estimate --method thesis* is the thesis's baseline.

*--fri-fault* _KIND_
	Test hook: once palpad's commands have moved the arm, one monitoring message carries this
	fault, for palpad's command guard to catch: *nan-measured* (a measured joint position is NaN)
	or *send-period* (the message's send period one more than configured).

*--fri-endpoint* _MODE_
	Where the FRI controller sends from. *loopback* (the default): from 127.0.0.2:P to
	127.0.0.1:P. *reply*: from 127.0.0.1:Q to P, for a client that answers the sender (the KUKA
	FRI Client SDK started without a controller address). *netns*: from P inside a network
	namespace of its own behind a veth pair, for a client that binds INADDR_ANY:P and connects
	to controller:P (the SDK given the controller's address); needs root and *ip*(8).

*--fri-port* _P_
	The FRI client's UDP port (the SDK's default is 30200). Default: a free one, named in
	_endpoints.json_.

*--gripper-transport* _LINK_
	The gripper's link that _palpad.yaml_ names (palpad's *gripper.transport*): *tcp* (the
	default), *udp* (the gripper's UDP port, and a port free for palpad to bind as
	*gripper.local_port*), or *serial* (a pseudo-terminal, _DIR/gripper.pty_). TCP is served
	always.

*--finger-transport* _LINK_
	The fingertips' link that _palpad.yaml_ names (palpad's *fingers[i].transport*), both
	fingers: *tcp* (the default) or *serial* (their pseudo-terminals; both are served always),
	or *wsg_script*: the fingertips are plugged into the gripper's finger ports and read through
	its script (0xB0 to 0xB2 answer both fingertips' frames, one answer per 20 ms of world time,
	the script's ~50 Hz); they then have no link of their own.

*--control* _PATH_
	The operator's control socket (a Unix stream socket, mode 0660; see OPERATOR). Default:
	_DIR/operator.sock_. A socket file nobody listens on is replaced; a live socket or another
	file is an error. _endpoints.json_ names it (*control*).

*-h*, *--help*
	Print the options and exit.

# OPERATOR

*palpa-sim operator* sends one request to a running palpa-sim, at the socket given by *--control*
_PATH_ or named in _DIR/endpoints.json_ by *--runtime-dir* _DIR_, and prints the answer (with
*--json*: the answer line as palpa-sim sent it).

*place* _NAME_
	Puts the catalog object _NAME_ on its support between the fingers. Refused while an object is in
	the cell (take it or swap), while the gripper moves or is open less than the object's width
	plus the pads and 1 mm, or while the arm is more than 1° from its loading pose (the start pose)
	on any joint.

*take*
	Takes the object away: refused while the fingers hold it (grip or lifted) or the arm is away
	from its loading pose. A fallen object is taken wherever the arm is.

*swap* _NAME_
	*take*, then *place* _NAME_, all checks before either: refused, nothing changes.

*put-back*
	Puts a fallen object back on its support between the fingers. Refused when it is not fallen,
	the gripper is not open wide enough or the arm is away from its loading pose.

*status*
	What is in the cell, whether it fell, the gripper and how far the arm is from its loading pose.

Every refusal says why, e.g. _the fingers hold denkmit_m (grip 10.0 N): open the gripper first_ or
_the arm is away from its loading pose (joint A2 12.3° off, at most 1.0° on every joint): bring it
back first_. On the socket each request is a line of text (at most 1024 bytes) and each answer a
line of JSON; _truth.json_ follows the object in the cell. Exit status of *palpa-sim operator*: 0
done, 1 refused (the reason on stderr), 2 an error (no socket, a bad request, no answer).

# SIGNALS

*SIGTERM*, *SIGINT*
	Close every endpoint, remove _endpoints.json_ and exit 0; the rest of the runtime folder stays.

# EXIT STATUS

*0*
	Ended by SIGTERM or SIGINT, or the trace of *--record-trace* was written.

*1*
	A bad catalog, an unknown object, a bad *--speed*, a runtime folder that cannot be created or
	written (or too long for the socket path), an unreadable or bad starting configuration or
	calibration file, 127.0.0.2 or the control socket cannot be bound: a message starting
	*palpa-sim:* on stderr.

*2* or more
	A command-line usage error, as CLI11 reports it.

# FILES

_/usr/share/palpa/catalog.yaml_
	The object catalog: pads, sensor noise and biases, and the objects (mass, centre of mass,
	width, stiffness, friction).

_/usr/share/palpa/sim.yaml_
	The default starting configuration; its calibration paths resolve against its folder.

_/usr/share/palpa/fingers/sim1/_, _/usr/share/palpa/fingers/sim2/_
	The simulated fingertips' calibrations (a linear matrix, a network file); the emulated sensors
	use the same files for their forward model.

# EXAMPLES

```
palpa-sim --catalog /usr/share/palpa/catalog.yaml --object denkmit_m --runtime-dir /tmp/cell &
palpad --config /tmp/cell/palpad.yaml &
PALPA_SOCKET=/tmp/cell/palpad.sock palpactl explore --label denkmit_m
palpa-sim operator --runtime-dir /tmp/cell swap resin_block
```

# SEE ALSO

*palpad*(8), *palpactl*(1), _/usr/share/doc/palpa/README.md_
