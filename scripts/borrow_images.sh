# Sourced by scripts/knowledge_results.sh and scripts/statistics_results.sh.
# borrow_images_into ROOT NAME FROM: links ROOT/FROM's images and STR outputs
# into ROOT/NAME, a knowledge-only variant of the same frames (other
# calibration, attitude knowledge or sensor model; `simulate --norender`),
# after checking that the two frames.csv agree in every column but the
# knowledge ones (attitude, mounting, Sun).
truth_columns() {
  /usr/bin/python3 - "$1" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
knowledge = ("q_body_from_j2000_", "q_cam_from_body_", "sun_in_cam_")
keep = [i for i, h in enumerate(rows[0]) if not h.startswith(knowledge)]
for r in rows:
    print(",".join(r[i] for i in keep))
PY
}

borrow_images_into() {
  local root=$1 name=$2 from=$3
  if ! diff -q <(truth_columns "$root/$from/frames.csv") \
                <(truth_columns "$root/$name/frames.csv") > /dev/null; then
    echo "$(basename "$0" .sh): $name: truth columns differ from $from; cannot share its images" >&2
    exit 1
  fi
  [[ -e "$root/$name/images" ]] || ln -s "$(realpath "$root/$from/images")" "$root/$name/images"
  [[ -e "$root/$name/str" ]] || ln -s "$(realpath "$root/$from/str")" "$root/$name/str"
}
