palpa-sim(1)

; The man page of palpa-sim, in scdoc (cmake/Packaging.cmake turns it into troff). Keep it true to
; `palpa-sim --help` (tools/sim/main.cpp) and docs/sim.md; tests/packaging/check_man.sh checks
; that every option of --help is here.

# NAME

palpa-sim - the simulated palpa cell: KUKA FRI controller, WSG 50 and two fingertips on loopback

# SYNOPSIS

*palpa-sim* *--catalog* _FILE_ *--object* _NAME_ [*--seed* _N_] [*--speed* _X_ | *--lockstep*] [*--runtime-dir* _DIR_] [*--config* _FILE_] [*--fri-endpoint* _MODE_] [*--fri-port* _P_]

*palpa-sim* *--catalog* _FILE_ *--object* _NAME_ [*--seed* _N_] *--record-trace* _FILE_

# DESCRIPTION

*palpa-sim* puts one physical world (an arm, a gripper, an object from the catalog between its
fingers, the contact, the slide friction and the sensors' effects) behind emulators of the three
devices palpad talks to, so that *palpad*(8) drives it over the real wire protocols and cannot tell
it from the cell. Everything listens on loopback, on ports the system chooses: any number of
simulators with different runtime folders run side by side.

The FRI controller binds 127.0.0.2 with the client's port number and sends to 127.0.0.1, as the
real controller sends from its own address. The WSG 50 listens on TCP; each fingertip on a
pseudo-terminal (_DIR/NAME.pty_ links to it) and on TCP.

Once every endpoint listens, palpa-sim writes _DIR/palpad.yaml_ (a configuration palpad can run
with as it is), _DIR/truth.json_ (the simulated object's properties) and _DIR/endpoints.json_, then
prints *palpa-sim ready:* _DIR_ on stdout. *palpa-sim ... --runtime-dir* _D_ *&*
*palpad --config* _D/palpad.yaml_ is a working cell.

# OPTIONS

*--catalog* _FILE_
	The object catalog; required. The package installs _/usr/share/palpa/catalog.yaml_.

*--object* _NAME_
	The catalog object between the fingers; required. An unknown name lists the known ones.

*--seed* _N_
	Seed of everything random in the world (default 1): the same seed gives the same world.

*--speed* _X_
	World time per wall time, 0 < _X_ ≤ 1000 (default 1, real time); every emulator follows.

*--lockstep*
	Lockstep time: the world moves one FRI send period per monitoring message, and the next message
	goes out as soon as the client answered the previous one (an answer missing for 1 s of wall
	time is missed). The world runs as fast as palpad answers; not with *--speed*.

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

*-h*, *--help*
	Print the options and exit.

# SIGNALS

*SIGTERM*, *SIGINT*
	Close every endpoint, remove _endpoints.json_ and exit 0; the rest of the runtime folder stays.

# EXIT STATUS

*0*
	Ended by SIGTERM or SIGINT, or the trace of *--record-trace* was written.

*1*
	A bad catalog, an unknown object, a bad *--speed*, a runtime folder that cannot be created or
	written (or too long for the socket path), an unreadable or bad starting configuration or
	calibration file, or 127.0.0.2 cannot be bound: a message starting *palpa-sim:* on stderr.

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
```

# SEE ALSO

*palpad*(8), *palpactl*(1), _/usr/share/doc/palpa/README.md_
