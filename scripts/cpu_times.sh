# Sourced by scripts/test.sh and scripts/sanitize.sh: CPU seconds per phase. On a shared machine
# wall time says little, so the test command reports user + sys CPU, the figure README.md quotes.
#
#   cpu_phase NAME   records the CPU spent since the previous cpu_phase (or since sourcing)
#   cpu_report TITLE prints every phase recorded and the total
#
# Only the children this shell has waited for count (every phase runs in the foreground).
# `times` must run in this shell itself: in a pipe or $(...) it would report a fresh subshell's
# zeros, hence the file.
cpu_times_file=$(mktemp)
trap 'rm -f "$cpu_times_file"' EXIT
cpu_now() {  # sets $cpu
    times >"$cpu_times_file"
    cpu=$(awk 'NR == 2 { for (i = 1; i <= 2; i++) { split($i, t, /[ms]/); s += t[1] * 60 + t[2] } }
               END { printf "%.1f", s }' "$cpu_times_file")
}
cpu_phases=()
cpu_now
cpu_start=$cpu
cpu_last=$cpu
cpu_phase() {
    cpu_now
    cpu_phases+=("$(awk -v a="$cpu_last" -v b="$cpu" -v n="$1" 'BEGIN { printf "%-24s %7.1f s", n, b - a }')")
    cpu_last=$cpu
}
cpu_report() {
    cpu_now
    printf '\n%s: CPU seconds (user + sys) per phase\n' "$1"
    printf '  %s\n' "${cpu_phases[@]}"
    awk -v a="$cpu_start" -v b="$cpu" 'BEGIN { printf "  %-24s %7.1f s\n", "total", b - a }'
}
