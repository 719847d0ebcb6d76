#!/usr/bin/env bash
# voice_corpus (CTest): makes the synthesized corpus once (tools/voice_corpus, cached in the
# build directory), runs ermvoice's recognizer over it in the five conditions (ermvoice_corpus),
# leaves the figures in BUILD/voice_figures.json (tools/bench reads them) and checks them.
# Checked against the issue's targets where they are met today: false accepts on the clean
# distractors <= 0.5 % and the latency p95 <= 300 ms of audio.  Not met (README, "Spoken
# commands"): accuracy >= 97 % clean and at 20 dB, >= 90 % at 10 dB, false accepts <= 0.5 % in
# noise.  Those are REGRESSION GUARDS, not the targets: floors a little under the figures
# measured on this corpus (clean 0.399, 20 dB 0.457, 10 dB 0.177, false accepts 0.028), so that
# a change that makes recognition worse fails.  The margin covers the 1-3 points the figures
# moved by between two syntheses when sox's dither was unseeded (tools/voice_corpus now seeds it).
set -euo pipefail
root=$1 build=$2 eval=$3
"$root/tools/voice_corpus" "$build/voice_corpus"
"$eval" --corpus "$build/voice_corpus" --jobs 2 --json >"$build/voice_figures.json.tmp"
mv "$build/voice_figures.json.tmp" "$build/voice_figures.json"
python3 - "$build/voice_figures.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
f = d["figures"]
for name, c in sorted(d["conditions"].items()):
    print(f"{name:9s} accuracy {100 * c['accuracy']:5.1f} % ({c['correct']}/{c['commands']})  "
          f"false accepts {c['false_accepts']}/{c['distractors']}")
print("figures", json.dumps(f))
clean = d["conditions"]["clean"]
checks = [
    ("clean false accepts <= 0.5 % (target)", clean["false_accepts"] <= 0.005 * clean["distractors"]),
    ("latency_ms_p95 <= 300 (target)", f["latency_ms_p95"] <= 300),
    ("false_accept_rate <= 0.04 (regression guard; target 0.005 not met)", f["false_accept_rate"] <= 0.04),
    ("accuracy_clean >= 0.37 (regression guard; target 0.97 not met)", f["accuracy_clean"] >= 0.37),
    ("accuracy_20db >= 0.42 (regression guard; target 0.97 not met)", f["accuracy_20db"] >= 0.42),
    ("accuracy_10db >= 0.15 (regression guard; target 0.90 not met)", f["accuracy_10db"] >= 0.15),
]
bad = [n for n, ok in checks if not ok]
for n, ok in checks:
    print(("ok   " if ok else "FAIL ") + n)
sys.exit(1 if bad else 0)
PY
