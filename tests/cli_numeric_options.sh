#!/usr/bin/env bash
# Every numeric option, table-driven: values below, at and above its range, non-numbers
# and empty strings. Out-of-range and malformed values exit 2 with one line naming the
# option and write nothing; the range's own ends are accepted.
set -u
rowtrace=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
fail=0
checked=0

"$rowtrace" render whitted --size 16x8 -q --profile profile.csv -o ref.png || { echo "FAIL setup render"; exit 1; }
render=(render whitted --size 8x8 -q --no-image)
adaptive=(render whitted --size 8x8 -q --no-image --aa-max 1024)
simulate=(simulate --profile profile.csv --workers 1-2 --schedule dynamic)
compare=(compare ref.png ref.png)
ao=(render whitted --size 8x8 -q --no-image --ao 1)

refused() {  # option value command...
  local option=$1 value=$2
  shift 2
  "$@" "$option" "$value" >stdout 2>stderr
  local rc=$? lines
  lines=$(wc -l <stderr)
  checked=$((checked + 1))
  if [[ $rc -ne 2 || $lines -ne 1 ]] || ! grep -q -- "$option" stderr || [[ -s stdout ]]; then
    echo "FAIL $option '$value' should be refused with exit 2 and one line naming $option; exit $rc:"
    cat stderr
    fail=1
  fi
  if compgen -G "*.png" | grep -qv '^ref.png$'; then echo "FAIL $option '$value' left an image"; fail=1; fi
}

accepted() {  # option value command...
  local option=$1 value=$2
  shift 2
  "$@" "$option" "$value" >stdout 2>stderr
  local rc=$?
  checked=$((checked + 1))
  # compare may exit 1 (threshold not met); only 2 means the value was refused.
  if [[ $rc -eq 2 || ($rc -ne 0 && $3 != compare) ]]; then
    echo "FAIL $option '$value' should be accepted; exit $rc:"
    cat stderr
    fail=1
  fi
}

# command-array option low high kind(whole|real|real-open: the low end itself excluded)
table=(
  "render --aa 1 1024 whole"
  "render --aa-max 4 1024 whole"
  "adaptive --aa-min 2 1024 whole"
  "adaptive --aa-threshold 0 255 real-open"
  "render --depth 1 64 whole"
  "render --min-weight 0 1 real"
  "render --seed 0 4294967295 whole"
  "render --threads 1 4096 whole"
  "render --ao 0 4096 whole"
  "ao --ao-distance 0 1e30 real-open"
  "render --step 1 16 whole"
  "render --koef 0 255 whole"
  "render --threshold 0 255 whole"
  "simulate --width 1 32768 whole"
  "simulate --latency-us 0 10000000 real"
  "simulate --bandwidth-mbs 0 10000000 real-open"
  "simulate --message-us 0 10000000 real"
  "simulate --cores-per-node 1 4096 whole"
  "simulate --ranks-per-node 1 4096 whole"
  "simulate --threads 1 4096 whole"
  "simulate --cost-scale 0 1000000 real-open"
  "simulate --serial-seconds 0 1000000000 real-open"
  "simulate --poll-us 0 10000000 real"
  "compare --min-psnr 0 1000 real"
  "compare --min-ssim -1 1 real"
)
for row in "${table[@]}"; do
  read -r command option low high kind <<<"$row"
  declare -n cmd=$command
  run=("$rowtrace" "${cmd[@]}")
  if [[ $kind == whole ]]; then
    refused "$option" "$((low - 1))" "${run[@]}"
    accepted "$option" "$low" "${run[@]}"
    accepted "$option" "$high" "${run[@]}"
    refused "$option" "$((high + 1))" "${run[@]}"
    refused "$option" "1.5" "${run[@]}"
    refused "$option" "99999999999999999999" "${run[@]}"
  else
    if [[ $kind == real-open ]]; then
      refused "$option" "$low" "${run[@]}"
      accepted "$option" "$low.001" "${run[@]}"
    else
      refused "$option" "$(python3 -c "print($low - 0.5)")" "${run[@]}"
      accepted "$option" "$low" "${run[@]}"
    fi
    accepted "$option" "$high" "${run[@]}"
    refused "$option" "$(python3 -c "print($high * 2)")" "${run[@]}"
    refused "$option" "nan" "${run[@]}"
    refused "$option" "inf" "${run[@]}"
  fi
  refused "$option" "abc" "${run[@]}"
  refused "$option" "" "${run[@]}"
  refused "$option" "4x" "${run[@]}"
  unset -n cmd
done

# --ao turns ambient occlusion on for a scene without it; a distance alone has nothing to limit.
refused --ao-distance 2 "$rowtrace" "${render[@]}"
if ! "$rowtrace" render whitted --size 16x8 -q -o ao.png --ao 8 || cmp -s ao.png ref.png; then
  echo "FAIL --ao 8 did not render, or left the image as it was"; fail=1
fi
rm -f ao.png

((fail == 0)) && echo "numeric options: all $checked checks passed"
exit $fail
