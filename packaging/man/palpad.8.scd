palpad(8)

; The man page of palpad, in scdoc (cmake/Packaging.cmake turns it into troff). Keep it true to
; `palpad --help` (daemon/main.cpp) and docs/interfaces.md; tests/packaging/check_man.sh checks
; that every option of --help is here.

# NAME

palpad - tactile exploration daemon for a KUKA iiwa, a WSG 50 gripper and two fingertip sensors

# SYNOPSIS

*palpad* *--config* _FILE_ [*--socket* _PATH_]

*palpad* *--config* _FILE_ *--replay* _CAPTURE_ [*--speed* _X_]

*palpad* *--check-config* _FILE_

*palpad* *--version* | *--help*

# DESCRIPTION

*palpad* drives a KUKA LBR iiwa 7 R800 over the Fast Robot Interface (FRI), a Weiss WSG 50
gripper and two fingertip force/torque sensors through a tactile exploration of the object
between the fingers: contact, rotate, squeeze and slide phases, from which it estimates the
object's mass, centre of mass, stiffness and friction coefficients, and, with a trained model,
recognises it. Every run is kept in an SQLite store with its trace, and recorded as a pcapng
capture of every device exchange.

One event loop answers the FRI cycle, the gripper, the fingertips and a Unix socket that speaks
JSON-RPC 2.0, one object per line; *palpactl*(1) is its client. Every command sent to the arm
passes a command guard (finite, inside the joint limits, within the joint speed limit of the last
safe command); a rejected command stops the run and holds the arm until it is acknowledged
(*palpactl ack-fault*).

Under systemd (*palpad.service*, *palpad.socket*) palpad runs as user _palpa_, takes its socket
from socket activation, and reports *Type=notify* readiness once the configuration is valid and the
socket listens, a watchdog while its event loop is healthy, and its devices and phase as *STATUS=*.
Started by hand, it binds *api.socket* itself. Its log goes to stderr: coloured on a terminal,
with syslog priorities under journald.

# OPTIONS

*--config* _FILE_
	Run with this configuration file (YAML). Relative paths in it, such as the fingertip
	calibration files, resolve against the file's folder. Every key, its range and its default:
	/usr/share/doc/palpa/README.md and the project's docs/configuration.md.

*--check-config* _FILE_
	Validate a configuration file, and the recognition model it names, and exit: 0 when valid,
	1 with the key path (or the YAML line and column) and the reason on stderr. Unknown keys are
	errors. Excludes *--config*.

*--socket* _PATH_
	With *--config*: bind the API socket here instead of *api.socket*.

*--replay* _CAPTURE_
	With *--config*: run the explorer against a capture palpad recorded of a run, instead of the
	devices; nothing is opened and nothing goes into the store. Prints the run's result (the
	JSON of *palpactl explore --json*) on stdout and exits 0 when the replay followed the capture
	to its end and reached the recorded result, 1 with the first difference (device, direction,
	packet, offset, bytes; or the first result field that differs) on stderr.

*--speed* _X_
	With *--replay*: pace by the recorded times, _X_ capture seconds per second (default: as fast
	as possible).

*--version*
	Print the version and exit.

*-h*, *--help*
	Print the options and exit.

# SIGNALS

*SIGHUP*
	Re-read the configuration file (*systemctl reload palpad*). An invalid file is logged with its
	error and the running configuration stays. *logging.level* changes at once; changes in the
	other sections, which belong to the socket or to device sessions, are logged as taking effect
	after a restart.

*SIGTERM*, *SIGINT*
	Stop cleanly: every operation is cancelled, clients are closed, the socket file is removed
	and the log flushed; exit 0. A run still in progress is kept in the store as _interrupted_.

# EXIT STATUS

*0*
	Stopped by SIGTERM or SIGINT; *--check-config*: the file is valid; *--replay*: the replay
	reached the recorded result.

*1*
	The configuration is invalid or palpad could not start (the reason is logged);
	*--check-config*: the file is invalid; *--replay*: the replay diverged or ended early.

*2*
	Usage error on the command line.

*70*
	An internal error (a bug, or memory exhausted), said in one line on stderr.

# FILES

_/etc/palpa/palpad.yaml_
	The configuration the unit starts palpad with (a conffile of the Debian package). Its relative
	calibration paths (_fingers/finger1.net_, _fingers/finger2.net_) name files in
	_/etc/palpa/fingers/_, which the cell's sensors come with.

_/run/palpa/palpad.sock_
	The API socket (*api.socket*; bound by *palpad.socket* under systemd, mode 0660, group
	_palpa_).

_/var/lib/palpa/palpa.db_
	The run store (*store.database*): every run's configuration, samples, events and result.

_/var/lib/palpa/captures/_
	One pcapng capture per run (*store.capture_dir*), replayable with *--replay*.

_/usr/lib/systemd/system/palpad.service_, _/usr/lib/systemd/system/palpad.socket_
	The units; *systemd-analyze security palpad.service* rates the sandbox below 2.0.

_/usr/lib/sysusers.d/palpa.conf_, _/usr/lib/tmpfiles.d/palpa.conf_
	The user _palpa_ (member of _dialout_ for the serial ports), the group _palpa-operators_
	(members may move the robot over the socket: *api.operator_group*), and palpad's folders.

# EXAMPLES

Check the configuration, then start palpad under systemd:

```
palpad --check-config /etc/palpa/palpad.yaml
systemctl enable --now palpad.socket palpad.service
journalctl -u palpad
```

Replay run 12's capture:

```
palpad --config /etc/palpa/palpad.yaml --replay /var/lib/palpa/captures/run-12.pcapng
```

# SEE ALSO

*palpactl*(1), *palpa-sim*(1), *systemd.service*(5), *systemd-sysusers*(8),
*systemd-tmpfiles*(8), _/usr/share/doc/palpa/README.md_
