# Sourced by the device-prebuild scripts: sync_src REV DIR puts the files of revision REV at DIR
# (a `git archive`), copying only those that differ (and touching them, so that ninja rebuilds
# what they reach and nothing else) and removing files REV does not have; DIR/build is kept.
sync_src() {
  local rev=$1 dir=$2 tmp
  mkdir -p "$dir"
  tmp=$(mktemp -d)
  git archive "$rev" | tar -x -C "$tmp"
  (cd "$tmp" && find . -type f) | while read -r f; do
    cmp -s "$tmp/$f" "$dir/$f" || { mkdir -p "$(dirname "$dir/$f")"; cp -p "$tmp/$f" "$dir/$f"; touch "$dir/$f"; }
  done
  (cd "$dir" && find . -path ./build -prune -o -type f -print) | while read -r f; do [[ -e $tmp/$f ]] || rm -f "$dir/$f"; done
  rm -rf "$tmp"
}
