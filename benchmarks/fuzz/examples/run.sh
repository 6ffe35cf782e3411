#!/usr/bin/env bash
# The bad inputs issue 26 lists, each run as a user would: prints each one's exit code,
# its count of stderr lines and the lines, then what was left behind in the scratch folder.
export MUJOCO_GL=egl
REPO=$(cd "$(dirname "$0")/../../.." && pwd)
H=$REPO/.venv/bin/hitogata
PY=$REPO/.venv/bin/python
D=$REPO/tests/data
W=$(mktemp -d)
L=$(mktemp -d)  # this script's own notes, kept out of the folder it checks
cd "$W"
$PY "$REPO/benchmarks/fuzz/examples/make_inputs.py"
$H camera --from $D/calibration/pose2sim_Calib.toml --name cam01 --out cam.json >/dev/null
$PY - <<'PY'
import json
d = json.load(open("cam.json")); d["distortion"] = [1e30, 0, 0, 0]; json.dump(d, open("dist1e30.json", "w"))
PY
$H ica fit walk.npz --out ica.npz >/dev/null
$PY - <<'PY'
import numpy as np
d = dict(np.load("ica.npz")); d["signal_names"] = np.array([f"s{i}" for i in range(len(d["signal_names"]))]); np.savez("ica_names.npz", **d)
PY
mkdir -p synthdir && echo keep > synthdir/keyframes.json && echo keep > synthdir/camera.json && echo keep > synthdir/truth.npz
ls -A > $L/before.txt
ex() {
  local label="$1"; shift
  "$@" >$L/out.txt 2>$L/err.txt; rc=$?
  n=$(grep -c . $L/err.txt)
  printf '%s\t| rc %s | %s line(s) | %s\n' "$label" "$rc" "$n" "$(head -c 300 $L/err.txt | tr '\n' ' ')"
}
ex "0-byte npz" $H info empty.npz
ex "truncated npz" $H torques trunc.npz --out t.csv
ex "qpos strings" $H info strings.npz
ex "YAML empty" $H camera --from empty.yml --out c1.json
ex "YAML bad indent" $H camera --from badindent.yml --out c2.json
ex "YAML not YAML" $H camera --from notyaml.yml --out c3.json
ex "JSON 100k deep" $H interpolate deep.json --mode joint --out i1.npz
ex "frame 10**30" $H interpolate frame1e30.json --mode joint --out i2.npz
ex "synth --seed -1" $H synth walk.npz --out s1 --seed -1
ex "estimate --seed -1" $H estimate v.mp4 --keyframes k.json --camera cam.json --out e.npz --seed -1
ex "ica fit seed 2^32+5" $H ica fit walk.npz --out i.npz --seed 4294967301
ex "synth --noise-deg inf" $H synth walk.npz --out s2 --noise-deg inf
ex "import --fps 1e9" $H import $D/motions/mixamo_walk.bvh --out m.npz --fps 1e9
ex "render --fps 1e9" $H render walk.npz --out r.mp4 --fps 1e9
ex "ica fit --fps 1e9" $H ica fit walk.npz --out i3.npz --fps 1e9
ex "interpolate --fps 1e9" $H interpolate fps0.json --mode joint --out i4.npz --fps 1e9
ex "storyboard frame 10^8" $H interpolate frame1e8.json --mode joint --out i5.npz
ex "render --fovy 0" $H render walk.npz --out r.mp4 --fovy 0
ex "render 1e300 fps motion" $H render fps1e300.npz --out r.mp4
ex "ica fit hinge 1e300" $H ica fit hinge1e300.npz --out i6.npz
ex "render --width 0" $H render walk.npz --out r.mp4 --width 0
ex "render --height 0" $H render walk.npz --out r.mp4 --height 0
ex "import --source-fps 0" $H import $D/motions/cmu_playground.amc --asf $D/motions/cmu_playground.asf --source-fps 0 --out m2.npz
ex "storyboard fps 0" $H interpolate fps0.json --mode joint --out i7.npz
ex "truncated AMC" $H import cut.amc --asf $D/motions/cmu_playground.asf --out m3.npz
ex "BVH Frame Time 1e-300" $H import ft.bvh --out m4.npz
ex "hinge 1e300: info" $H info hinge1e300.npz
ex "hinge 1e300: export" $H export hinge1e300.npz --out x.bvh
ex "hinge 1e300: plot" $H plot hinge1e300.npz --out p.png
ex "hinge 1e300: render" $H render hinge1e300.npz --out r.mp4
ex "hinge 1e300: torques --check" $H torques hinge1e300.npz --out t2.csv --check
ex "NaN ypr beside quat" $H interpolate nanypr.json --mode joint --out i8.npz
ex "height_m NaN" $H interpolate hnan.json --mode joint --out i9.npz
ex "height_m negative" $H interpolate hneg.json --mode joint --out i10.npz
ex "height_m string" $H interpolate hstr.json --mode joint --out i11.npz
ex "ica fit still motion" $H ica fit still.npz --out i12.npz
ex "ICA names mismatch" $H ica isolate walk.npz --ica ica_names.npz --component 1 --out iso.npz
ex "camera --scale 1e-9" $H camera --from $D/calibration/pose2sim_Calib.toml --name cam01 --scale 1e-9 --out c4.json
ex "distortion 1e30" $H render walk.npz --camera dist1e30.json --out r.mp4
ex "CSV header only" $H info header.csv
ex "render --azimuth inf" $H render walk.npz --out r.mp4 --azimuth inf
ex "ica fit 1e300 fps" $H ica fit fps1e300.npz --out i13.npz
ex "synth over keyframes.json" $H synth walk.npz --out synthdir --frames 10 --width 64 --height 48
ex "PNG named .npz" $H info png.npz
ex "render --fovy -10" $H render walk.npz --out r.mp4 --fovy -10
ex "ica plot bad file: name" $H ica plot empty.npz --out p2.png
ex "synth --width 63" $H synth walk.npz --out s3 --width 63
ex "pose file foreign format" $H interpolate foreign.json --mode joint --out i14.npz
ex "--focal with --camera" $H keyframes v.mp4 --landmarks l.npz --camera cam.json --focal 1000 --every 10 --out k2.json
ls -A > $L/after.txt
echo "left behind:"; diff $L/before.txt $L/after.txt; cat synthdir/keyframes.json
