#!/usr/bin/env bash
# make-triplets and pretrain-shards killed with SIGKILL at several points while they write (as
# soon as 1, then 4, then 9 ... finished shards are in <out>.partial), rerun after every kill, finish with the bytes of an uninterrupted run; and a full disk
# (a small tmpfs, where the test may mount one) is a named error that leaves nothing behind.
# Reads the inputs of a finished demo run (the demo_output fixture).
#   kill_resume.sh BIN_DIR DEMO_OUT WORK
set -euo pipefail
bin=$1
demo=$2
work=$3
src=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$work"
mkdir -p "$work"

triplets_cmd() {  # OUT: make-triplets on the demo's train instructions, 200 triplets a shard (106 shards)
  "$bin/make-triplets" --instructions "$demo/instructions_train.json" "$demo/synth_train_argmax.json" \
    --connectivity "$demo/world/graphs" --features "$demo/features" --per-shard 200 --threads 1 -o "$1"
}
pretrain_cmd() {  # OUT: pretrain-shards of the uninterrupted triplet set, 200 records a shard
  "$bin/pretrain-shards" --triplets "$work/triplets_straight" --bert-vocab "$src/examples/data/bert-base-uncased-vocab.txt" \
    --per-shard 200 --seed 1 --threads 1 -o "$1"
}

# Files and their bytes, as "sha256  name" lines (the manifest included).
digest() { (cd "$1" && sha256sum $(ls | sort)); }

killed_runs() {  # NAME CMD: reruns CMD into $work/NAME, killing it when 1, 4, 9, ... shards are done
  local name=$1 cmd=$2 out="$work/$1" kills=0 target=1
  while :; do
    setsid bash -c "$(declare -f "$cmd"); bin='$bin' demo='$demo' src='$src' work='$work' $cmd '$out'" \
      > "$work/$name.run$kills.log" 2>&1 &
    local pid=$!
    while kill -0 $pid 2> /dev/null; do
      local done_shards
      done_shards=$( (find "$out.partial" -maxdepth 1 -name '*-[0-9]*.safetensors' 2> /dev/null || true) | wc -l)
      if ((done_shards >= target)); then
        kill -KILL -- -$pid 2> /dev/null || true
        break
      fi
      sleep 0.005
    done
    wait $pid 2> /dev/null || true
    [[ -f "$out/manifest.json" ]] && break
    kills=$((kills + 1))
    target=$(((kills + 1) * (kills + 1)))
    ((kills < 40)) || { echo "kill_resume: $name never finished"; exit 1; }
  done
  echo "$name: killed $kills times (at 1, 4, 9, ... finished shards), then finished"
  # Usually 10 kills; a tool that writes its last shards in one burst may finish between two polls.
  ((kills >= 1)) || { echo "kill_resume: $name was never killed while writing: too few shards to test"; exit 1; }
}

triplets_cmd "$work/triplets_straight" > "$work/triplets_straight.log" 2>&1
killed_runs triplets_killed triplets_cmd
diff <(digest "$work/triplets_straight") <(digest "$work/triplets_killed") \
  || { echo "kill_resume: the killed and rerun triplet set differs"; exit 1; }
[[ ! -e "$work/triplets_killed.partial" ]] || { echo "kill_resume: triplets_killed.partial left behind"; exit 1; }

pretrain_cmd "$work/pretrain_straight" > "$work/pretrain_straight.log" 2>&1
killed_runs pretrain_killed pretrain_cmd
diff <(digest "$work/pretrain_straight") <(digest "$work/pretrain_killed") \
  || { echo "kill_resume: the killed and rerun pre-training shards differ"; exit 1; }
[[ ! -e "$work/pretrain_killed.partial" ]] || { echo "kill_resume: pretrain_killed.partial left behind"; exit 1; }

# A full disk: a 1 MiB tmpfs holds a few shards, not the set.
disk="$work/small_disk"
mkdir -p "$disk"
if mount -t tmpfs -o size=1m tmpfs "$disk" 2> /dev/null; then
  trap 'umount "$disk" 2> /dev/null || true' EXIT
  set +e
  triplets_cmd "$disk/triplets" > "$work/full_disk.log" 2>&1
  rc=$?
  set -e
  cat "$work/full_disk.log" | tail -2
  ((rc == 1)) || { echo "kill_resume: a full disk gave exit $rc, not 1"; exit 1; }
  grep -q "No space left\|space" "$work/full_disk.log" || { echo "kill_resume: the full disk is not named"; exit 1; }
  leftovers=$(find "$disk" -mindepth 1 -maxdepth 1 ! -name triplets.partial | wc -l)
  ((leftovers == 0)) || { echo "kill_resume: a full disk left $leftovers outputs behind"; find "$disk"; exit 1; }
  torn=$(find "$disk" -name '*tmp*' | wc -l)
  ((torn == 0)) || { echo "kill_resume: a full disk left $torn half-written files"; find "$disk"; exit 1; }
  [[ ! -e "$disk/triplets/manifest.json" ]] || { echo "kill_resume: a manifest on a full disk"; exit 1; }
  echo "full disk: exit 1, named, no output left (the finished shards stay in .partial for a rerun)"
else
  echo "full disk: skipped (cannot mount a tmpfs here)"
fi
echo "kill_resume: make-triplets and pretrain-shards killed and rerun give the uninterrupted bytes"
