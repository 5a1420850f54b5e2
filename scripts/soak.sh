#!/usr/bin/env bash
# A long soak of a real swarm under churn (not run in CI; ctest -L soak is its 90 s sibling): three
# 2-link arms at 500 Hz, each agent and the coordinator a process on a host of its own (a network
# namespace on a bridge), run for H hours while, at instants drawn from the seed, agents are
# SIGKILLed and restarted into a fresh folder (joining the run under way), a host's link is cut
# and restored (a partition), and the coordinator is SIGKILLed and restarted with --resume (it
# takes the run over). Then the figures: RSS, fds and threads of every process after a warm-up
# and at its end, with their least-squares slopes; rows and rows lost (gaps in every CSV's seq
# column); the safe stops and their causes; the events (docs/hardening.md, "A long soak").
#
#   scripts/soak.sh [--hours H] [--seed N] [--out DIR] [--prefix DIR | --bin-dir DIR] [--domain D]
#                   [--sample-every S] [--log-every N] [--no-partitions]
#
# --hours      the churn's length (default 1; a fraction such as 0.05 for a quick check)
# --seed       the churn plan's seed (default 20261220)
# --out        where the run goes (default results/soak; a former soak's folder is emptied first):
#              soak.json, figures.txt, one folder per process incarnation (arm2-3/: its CSV, JSON, log)
# --prefix     an installed robosync (cmake --install build/ci --prefix DIR): DIR/bin
# --bin-dir    where robosync-agent and robosync-coordinator are (default build/default/bin, else
#              build/ci/bin); a private install keeps a rebuild from changing them mid-soak
# --domain     DDS domain (default 215; the test suite uses 100-200) and the hosts' subnet 10.D.0.0/24
# --sample-every  seconds between /proc samples (default 5)
# --log-every  a CSV row every N control steps (default 10: about 0.2 GB per hour)
# --no-partitions  no network namespaces (they need root): every process on this host's
#              loopback, kills and coordinator restarts only
#
# Prints a progress line every minute and the figures at the end; exits non-zero when a row was
# lost, a process crashed (ended by a signal the soak did not send, or with a non-zero status) or
# a resource grew beyond its bound (stated in the table's last lines and in scripts/soak_figures.py).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

hours=1
seed=20261220
out=results/soak
bin=""
domain=215
sample_every=5
log_every=10
partitions=1
warmup=30  # s after a process's start: discovery, joining, the first page faults
args=("$@")
while (($#)); do
  case $1 in
    --hours) hours=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --prefix) bin=$2/bin; shift 2 ;;
    --bin-dir) bin=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --sample-every) sample_every=$2; shift 2 ;;
    --log-every) log_every=$2; shift 2 ;;
    --no-partitions) partitions=0; shift ;;
    *) echo "soak.sh: unknown argument '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done
if [[ -z $bin ]]; then
  for b in build/default/bin build/ci/bin; do [[ -x $b/robosync-agent ]] && { bin=$b; break; }; done
fi
for exe in robosync robosync-agent robosync-coordinator; do
  [[ -x $bin/$exe ]] || { echo "soak.sh: no $bin/$exe (build first, or give --prefix / --bin-dir)" >&2; exit 1; }
done
bin=$(cd "$bin" && pwd)
((domain >= 0 && domain <= 232)) || { echo "soak.sh: --domain $domain: not in 0..232" >&2; exit 2; }
if ((partitions)) && { [[ $(id -u) != 0 ]] || ! command -v ip >/dev/null; }; then
  echo "soak.sh: partitions need root and iproute2 (network namespaces); --no-partitions runs without" >&2
  exit 1
fi
command -v python3 >/dev/null || { echo "soak.sh: python3 missing" >&2; exit 1; }
figures=$root/scripts/soak_figures.py

soak_us=$(python3 -c "print(round(float('$hours') * 3600e6))")
# The run outlasts the churn: the last restarted agents finish it, and every process's end is seen.
duration=$(python3 -c "print(float('$hours') * 3600 + 20)")
period=0.002  # 500 Hz, as the process tests: on a shared 2-core machine the loop keeps its rate

if [[ -n $(ls -A "$out" 2>/dev/null) && ! -e $out/params.json ]]; then
  echo "soak.sh: $out is not empty and not a soak's folder: give another --out" >&2
  exit 2
fi
rm -rf "$out"
mkdir -p "$out"
out=$(cd "$out" && pwd)
swarm=$out/soak.yaml
roles=(coordinator arm1 arm2 arm3)
ns=rsoak$domain
declare -A pid=() inc=() dir=() started=() addr=() exec_in=()
i=1
for r in "${roles[@]}"; do addr[$r]=10.$domain.0.$i; exec_in[$r]=""; i=$((i + 1)); done

# The demo swarm (config/three-arms-pdplus.yaml) at 500 Hz for the soak, each process on its host.
edits=(-e "s/^name: .*/name: soak-$$/" -e "s/^control_period: .*/control_period: $period/"
       -e "s/^duration: .*/duration: $duration/" -e "s/^log_every: .*/log_every: $log_every/")
if ((partitions)); then
  for r in arm1 arm2 arm3; do edits+=(-e "s/^  - id: $r\$/&\n    host: ${addr[$r]}/"); done
fi
{
  sed "${edits[@]}" config/three-arms-pdplus.yaml
  if ((partitions)); then echo "coordinator: {host: ${addr[coordinator]}}"; fi
  echo "dds: {domain: $domain, lease: 0.2}"
  echo "runtime: {ready_timeout: 60, start_delay: 0.5}"
} >"$swarm"
"$bin/robosync" validate "$swarm" >/dev/null

teardown_net() {
  ip netns del "$ns-sw" 2>/dev/null || true
  for r in "${roles[@]}"; do ip netns del "$ns-$r" 2>/dev/null || true; done
}
cleanup() {
  for r in "${roles[@]}"; do [[ -n ${pid[$r]:-} ]] && kill -KILL "${pid[$r]}" 2>/dev/null || true; done
  wait 2>/dev/null || true
  ((partitions)) && teardown_net
  return 0
}
trap cleanup EXIT
trap 'exit 130' INT TERM

if ((partitions)); then
  # One switch (a bridge in a namespace of its own) and one host per process: a partition is its
  # port on the switch going down, as a cable pulled; everything stays inside these namespaces.
  teardown_net
  ip netns add "$ns-sw"
  ip -n "$ns-sw" link add br0 type bridge
  ip -n "$ns-sw" link set br0 up
  for r in "${roles[@]}"; do
    ip netns add "$ns-$r"
    ip -n "$ns-sw" link add "p-$r" type veth peer name eth0 netns "$ns-$r"
    ip -n "$ns-sw" link set "p-$r" master br0 up
    ip -n "$ns-$r" addr add "${addr[$r]}/24" dev eth0
    ip -n "$ns-$r" link set eth0 up
    ip -n "$ns-$r" link set lo up
    exec_in[$r]="ip netns exec $ns-$r"  # exec's the command: $! is the process itself
  done
fi

python3 "$figures" schedule --seed "$seed" --soak-us "$soak_us" \
  $( ((partitions)) || echo --no-partitions) >"$out/plan.txt"
mapfile -t plan <"$out/plan.txt"

cat >"$out/params.json" <<EOF
{"seed": $seed, "hours": $hours, "domain": $domain, "control_period": $period, "log_every": $log_every,
 "duration": $duration, "warmup_s": $warmup, "sample_every_s": $sample_every, "partitions": $( ((partitions)) && echo true || echo false),
 "peers_per_robot": 2, "bin": "$bin", "command": "scripts/soak.sh ${args[*]}",
 "started_utc": "$(date -u +%Y-%m-%dT%H:%M:%SZ)", "git": "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)",
 "host": "$(uname -n), $(nproc) cores", "loadavg_start": "$(cut -d' ' -f1-3 /proc/loadavg)"}
EOF
printf 'role\tinc\tpid\tdir\tstart_s\tend_s\tstatus\thow\n' >"$out/processes.tsv"
printf 't\trole\tinc\tpid\trss_kib\tfds\tthreads\n' >"$out/samples.tsv"
printf 't\tkind\tvictim\thold_s\n' >"$out/events.tsv"

t0=${EPOCHREALTIME/./}
el=0
tick() { el=$((${EPOCHREALTIME/./} - t0)); }
secs() { printf -v "$1" '%d.%06d' $(($2 / 1000000)) $(($2 % 1000000)); }

start() {  # role [coordinator args]
  local r=$1 n d
  shift
  n=$((${inc[$r]:--1} + 1))
  inc[$r]=$n
  d=$out/$r-$n
  mkdir -p "$d"
  tick
  if [[ $r == coordinator ]]; then
    ${exec_in[$r]} "$bin/robosync-coordinator" --swarm "$swarm" --out "$d" "$@" >"$d/coordinator.log" 2>&1 &
  else
    ${exec_in[$r]} "$bin/robosync-agent" --swarm "$swarm" --robot "$r" --out "$d" >"$d/$r.log" 2>&1 &
  fi
  pid[$r]=$!
  dir[$r]=$d
  started[$r]=$el
}
ended() {  # role status how
  local s e
  tick
  secs s "${started[$1]}"
  secs e "$el"
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "${inc[$1]}" "${pid[$1]}" "${dir[$1]}" "$s" "$e" "$2" "$3" >>"$out/processes.tsv"
  pid[$1]=""
}
kill_now() {  # role: SIGKILL, reaped
  local st=0
  kill -KILL "${pid[$1]}" 2>/dev/null || true  # it may have ended on its own an instant ago
  { wait "${pid[$1]}"; } 2>/dev/null || st=$?  # bash's "Killed" line: this kill is the soak's own
  ended "$1" "$st" killed
}
crashes=0
reap() {  # every process that ended on its own; during the churn a crashed one is started again
  local r st t
  for r in "${roles[@]}"; do
    [[ -n ${pid[$r]} ]] || continue
    kill -0 "${pid[$r]}" 2>/dev/null && continue
    st=0
    wait "${pid[$r]}" || st=$?
    secs t "$el"
    if ((st != 0)); then
      echo "soak: $t s: $r #${inc[$r]} (pid ${pid[$r]}) ended with status $st: see ${dir[$r]}" >&2
      crashes=$((crashes + 1))
    fi
    ended "$r" "$st" exited
    if ((st != 0)) && [[ $1 == churn ]]; then
      if [[ $r == coordinator ]]; then start "$r" --resume; else start "$r"; fi
    fi
  done
}
alive() {
  local r n=0
  for r in "${roles[@]}"; do [[ -n ${pid[$r]} ]] && n=$((n + 1)); done
  echo "$n"
}
next_sample=0
sample() {
  local r p k v rest rss thr fdl t
  ((el >= next_sample)) || return 0
  next_sample=$((next_sample + sample_every * 1000000))
  secs t "$el"
  for r in "${roles[@]}"; do
    p=${pid[$r]}
    [[ -n $p && -r /proc/$p/status ]] || continue
    rss=0 thr=0
    while read -r k v rest; do
      case $k in VmRSS:) rss=$v ;; Threads:) thr=$v ;; esac
    done </proc/"$p"/status || continue
    fdl=(/proc/"$p"/fd/*)
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "$r" "${inc[$r]}" "$p" "$rss" "${#fdl[@]}" "$thr" >>"$out/samples.tsv"
  done
}

echo "soak: seed $seed, $hours h of churn, swarm $swarm, binaries $bin, out $out"
for r in arm1 arm2 arm3; do start "$r"; done
start coordinator
until grep -q "starts in" "$out/coordinator-0/coordinator.log" 2>/dev/null; do
  tick
  reap setup
  if [[ -z ${pid[coordinator]} ]] || ((el > 120000000)); then
    echo "soak: the swarm did not start:" >&2
    tail -5 "$out"/*/*.log >&2
    exit 1
  fi
  sleep 0.2
done
tick
run_t0=$el
end_us=$((run_t0 + soak_us))
echo "soak: run started $(date -u +%H:%M:%S) UTC; churn until $(date -u -d "@$(((t0 + end_us) / 1000000))" +%H:%M:%S) UTC, ${#plan[@]} events planned"

declare -A count=()
events=0
next=0           # index into the plan
pending_at=-1    # the end of the event under way (restart, heal, resume) [us since t0]
pending=""
next_progress=$((run_t0 + 60000000))
while true; do
  tick
  ((el < end_us || pending_at >= 0)) || break
  reap churn
  sample
  if ((pending_at >= 0 && el >= pending_at)); then
    read -r kind victim <<<"$pending"
    case $kind in
      kill) start "$victim" ;;
      partition) ip -n "$ns-sw" link set "p-$victim" up ;;
      coordinator) start coordinator --resume ;;
    esac
    pending_at=-1
  elif ((pending_at < 0 && next < ${#plan[@]})); then
    read -r at_us kind victim hold_us <<<"${plan[$next]}"
    if ((el >= run_t0 + at_us)); then
      # Serial: one event at a time, each at its planned instant or as soon as the last has ended.
      next=$((next + 1))
      [[ $kind == coordinator ]] && victim=coordinator
      if [[ $kind != partition && -z ${pid[$victim]} ]]; then
        reap churn  # it ended on its own just now (reported above) and was started again
      fi
      secs t $((el - run_t0))
      secs hold "$hold_us"
      printf '%s\t%s\t%s\t%s\n' "$t" "$kind" "$victim" "$hold" >>"$out/events.tsv"
      case $kind in
        kill | coordinator) kill_now "$victim" ;;
        partition) ip -n "$ns-sw" link set "p-$victim" down ;;
      esac
      events=$((events + 1))
      count[$kind]=$((${count[$kind]:-0} + 1))
      pending_at=$((el + hold_us))
      pending="$kind $victim"
    fi
  fi
  if ((el >= next_progress)); then
    next_progress=$((next_progress + 60000000))
    e=$(((el - run_t0) / 1000000))
    printf 'soak: %02d:%02d:%02d of %s h  events %d (kill %d, partition %d, coordinator %d)  alive %d/4  crashes %d  load %s\n' \
      $((e / 3600)) $((e / 60 % 60)) $((e % 60)) "$hours" "$events" "${count[kill]:-0}" "${count[partition]:-0}" \
      "${count[coordinator]:-0}" "$(alive)" "$crashes" "$(cut -d' ' -f1 /proc/loadavg)"
  fi
  sleep 0.2
done

echo "soak: churn over at $(date -u +%H:%M:%S) UTC after $events events; waiting for the run's end"
wait_until=$((el + 20000000 + 90000000))
while (($(alive) > 0)); do
  tick
  reap end
  sample
  if ((el > wait_until)); then
    for r in "${roles[@]}"; do
      if [[ -n ${pid[$r]} ]]; then
        echo "soak: $r #${inc[$r]} still running long after the run's end: killed" >&2
        kill -KILL "${pid[$r]}"
        wait "${pid[$r]}" || true
        ended "$r" 0 "hung"
      fi
    done
  fi
  sleep 0.5
done
sed -i "s/}\$/, \"loadavg_end\": \"$(cut -d' ' -f1-3 /proc/loadavg)\", \"ended_utc\": \"$(date -u +%Y-%m-%dT%H:%M:%SZ)\"}/" "$out/params.json"
python3 "$figures" figures "$out" | tee "$out/figures.txt"
exit "${PIPESTATUS[0]}"
