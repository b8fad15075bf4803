#pragma once
/// Zero force when the process is told to end. A haptic board holds its last torque until told otherwise
/// (the Haply V0.3 firmware has no watchdog), so SIGINT and SIGTERM must not end the process before every
/// open force device has been sent zero. InstallStopSignals() catches both: the handler only writes the
/// signal's number to a pipe; a thread of the guard's own then calls every registered stop (each device's
/// StopForExit: zero torque, forces off), records the signal (StopSignal()), and ends the process with the
/// signal's default action, at once or, when a grace time was given (the GUI, which ends its frame loop on
/// StopSignal() and closes its devices itself), after it. A second signal ends it at once (after the stops).

namespace kinhaptics::haptics {

using ForceStopFn = void (*)(void* ctx);

/// Installs the handlers and the guard's thread (once; later calls only change the grace time [s]).
void InstallStopSignals(double grace_s = 0.0);
/// The signal that asked the process to end, 0 before one came.
int StopSignal();
/// A stop to call when a signal comes (a device's, from its Open() to its Close()); the slot, or -1 when all
/// of the few slots are taken. Unregistering waits for a stop that is running.
int RegisterForceStop(ForceStopFn fn, void* ctx);
void UnregisterForceStop(int slot);
/// Calls every registered stop now (what the guard does on a signal; for tests).
void RunForceStops();

}  // namespace kinhaptics::haptics
