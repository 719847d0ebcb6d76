#pragma once
// `kin ROBOT VERB ARGS...`: the firmware's kinematics and analysis functions on the command
// line, one JSON object (or list) on stdout.  Bad arguments: usage on stderr, exit status 2.
// Each robot's handler lives in kin_<robot>.cpp; argv[0] is the verb.

int KinErm(int argc, char** argv);
int KinPa10(int argc, char** argv);
int KinGiru(int argc, char** argv);

// Helpers shared by the handlers.
namespace kin {
// Parses a finite double; false (and a message on stderr) otherwise.
bool ParseDouble(const char* text, double* out);
// Prints "usage: ..." on stderr and returns 2.
int Usage(const char* text);
}  // namespace kin
