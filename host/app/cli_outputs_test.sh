#!/bin/sh
# Output safety of the leapcast CLI as a property over kinds of output target, plus memory
# refusals, run against the built binary: usage cli_outputs_test.sh LEAPCAST WORKDIR.
# Faults need no root-only tricks: a full disk is `prlimit --fsize`, a read-only folder is entered
# as nobody (setpriv) when running as root, memory limits are LEAPCAST_MEMORY_LIMIT or
# `prlimit --as`. See docs/reliability.md.
set -eu
bin=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
cd "$work"

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
# run CMD...: runs it, keeping its exit status in $rc, stdout in out.txt, stderr in err.txt.
run() {
  set +e
  "$@" >out.txt 2>err.txt
  rc=$?
  set -e
}
# refused WANT CMD...: exit 2 with one line on stderr that contains WANT.
refused() {
  want=$1
  shift
  run "$@"
  [ "$rc" -eq 2 ] || fail "exit $rc, want 2: $* ($(cat err.txt))"
  # Progress lines may precede it; the error itself is one line.
  [ "$(grep -c '^leapcast: ' err.txt)" -eq 1 ] || fail "not one error line: $*: $(cat err.txt)"
  grep '^leapcast: ' err.txt | grep -q -- "$want" || fail "error lacks '$want': $*: $(cat err.txt)"
}
ok() {
  run "$@"
  [ "$rc" -eq 0 ] || fail "exit $rc, want 0: $* ($(cat err.txt))"
}
chr() { [ -c "$1" ] || fail "$1 is no longer a character device"; }
absent() { [ ! -e "$1" ] || fail "$1 was left behind"; }
no_temps() {
  if find . -name '.*.tmp-*' | grep -q .; then fail "temporaries left: $(find . -name '.*.tmp-*')"; fi
}

ok "$bin" phantom pipe -o ph --size 64x64x48
scene=ph/scene.json
render="$bin render $scene --method pure --size 48x48"

# Character devices are written in place; the node survives; a failed write is an error.
ok $render -o /dev/null --stats /dev/stdout
chr /dev/null
grep -q '"leap_status"' out.txt || fail "--stats /dev/stdout printed no stats"
# /dev/stdout redirected to a file: the file holds the stats alone, as JSON that parses; the
# summary line goes to stderr so it cannot corrupt the stream.
$render -o /dev/null --stats /dev/stdout >redirected.json 2>err.txt || fail "stats to a redirect"
[ "$(head -c 1 redirected.json)" = "{" ] || fail "the stats were overwritten: $(head -2 redirected.json)"
python3 -m json.tool redirected.json >/dev/null || fail "stdout is not JSON alone: $(tail -2 redirected.json)"
grep -q '^/dev/null: 48x48' err.txt || fail "the summary line is missing from stderr"
# An image on stdout is the PNG's bytes and nothing after them: the file ends with the IEND chunk.
$render -o /dev/stdout >stdout.png 2>err.txt || fail "image to stdout"
[ "$(tail -c 8 stdout.png | od -An -tx1 | tr -d ' \n')" = 49454e44ae426082 ] || fail "bytes after the PNG on stdout"
grep -q '^/dev/stdout: 48x48' err.txt || fail "the summary line is missing from stderr"
refused "No space left" $render -o img.png --stats /dev/full
chr /dev/full
absent img.png
refused "No space left" $render -o /dev/full
chr /dev/full

# All outputs are checked before any is written.
refused "does not exist" $render -o img.png --stats missing/s.json
absent img.png
absent missing
mkdir folder.png
refused "is a folder" $render -o folder.png
[ -d folder.png ] || fail "folder.png was replaced"

# A FIFO is written in place.
mkfifo fifo.png
cat fifo.png >from_fifo.png &
reader=$!
ok $render -o fifo.png
wait "$reader"
[ -p fifo.png ] || fail "fifo.png is no longer a FIFO"
[ "$(head -c 4 from_fifo.png | tail -c 3)" = "PNG" ] || fail "the FIFO did not carry a PNG"

# A read-only folder (entered as nobody when we are root, since root ignores permission bits).
mkdir ro
chmod 555 ro
as_user=""
if [ "$(id -u)" = 0 ]; then
  as_user="setpriv --reuid=65534 --regid=65534 --clear-groups"
  chmod o+rx . ph
fi
if [ -n "$as_user" ] && ! $as_user sh -c "test -x '$bin' && test -r '$PWD/$scene'"; then
  # The checkout is not reachable by nobody (e.g. under /root); output_file_test covers this.
  echo "cli_outputs_test: read-only folder case not run: nobody cannot reach $bin"
else
  refused "Permission denied" $as_user $render -o ro/img.png
  [ -z "$(ls -A ro)" ] || fail "something was left in the read-only folder"
fi

# Full disk, simulated by a file-size limit: a 2048x2048 PNG must fail whole, not truncated.
ok "$bin" render "$scene" --method pure --size 2048x2048 -o big_ok.png
[ "$(wc -c <big_ok.png)" -gt 30000 ] || fail "the 2048x2048 PNG is too small to test a limit"
refused "write failed" prlimit --fsize=30000 "$bin" render "$scene" --method pure --size 2048x2048 -o big.png
absent big.png
refused "write failed" prlimit --fsize=100000 "$bin" phantom pipe -o ph_full --size 64x64x48
absent ph_full
no_temps

# A temporary left by a killed (SIGKILL) writer is swept by the next write beside it; one of a
# live process is not.
sh -c 'exit 0' &
dead=$!
wait "$dead"
: >"ph/.pipe.nrrd.tmp-$dead-0"
: >"ph/.pipe.nrrd.tmp-$$-0"
ok "$bin" phantom pipe -o ph --size 64x64x48
absent "ph/.pipe.nrrd.tmp-$dead-0"
[ -e "ph/.pipe.nrrd.tmp-$$-0" ] || fail "a live process's temporary was swept"
rm "ph/.pipe.nrrd.tmp-$$-0"

# A failed prep leaves no folder behind.
refused "seed" "$bin" prep ph/pipe.nrrd -o newprep --seed-voxel 1000,1000,1000
absent newprep

# convert: every writable format reads back as the same volume; a bad target leaves nothing.
"$bin" info ph/pipe.nrrd | tail -n +2 >info_src.txt
for f in cv.nii.gz cv.nii cv.mha cv.nhdr; do
  ok "$bin" convert ph/pipe.nrrd "$f"
  "$bin" info "$f" | tail -n +2 >info_cv.txt
  cmp -s info_src.txt info_cv.txt || fail "convert to $f changed the volume: $(cat info_cv.txt)"
done
ok "$bin" convert ph/pipe.nrrd cvz.mha --compression gzip
"$bin" info cvz.mha | tail -n +2 | cmp -s info_src.txt - || fail "gzip MetaImage differs"
refused "unknown volume format for writing" "$bin" convert ph/pipe.nrrd cv.xyz
absent cv.xyz
refused "is not one of none, gzip" "$bin" convert ph/pipe.nrrd cv2.nrrd --compression lz4
absent cv2.nrrd
refused "no such file" "$bin" convert missing.nrrd cv3.nrrd
absent cv3.nrrd

# Standard output that cannot be written is a failure too.
set +e
"$bin" info ph/pipe.nrrd >/dev/full 2>err.txt
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "info >/dev/full exited $rc"

# Memory: refused before allocating, naming both figures.
refused "needs 16.8 GiB, this process can use 1.0 GiB" \
  env LEAPCAST_MEMORY_LIMIT=1G "$bin" phantom colon -o m1 --size 2048x2048x2048
absent m1
refused "needs 1.9 PiB" "$bin" phantom colon -o m2 --size 100000x100000x100000
absent m2
env -u LEAPCAST_MEMORY_LIMIT prlimit --as=3000000000 "$bin" phantom colon -o m3 \
  --size 2048x2048x2048 >out.txt 2>err.txt && fail "phantom under RLIMIT_AS succeeded" || true
grep -q "(RLIMIT_AS" err.txt || fail "no RLIMIT_AS refusal: $(cat err.txt)"
absent m3
refused "LEAPCAST_MEMORY_LIMIT" env LEAPCAST_MEMORY_LIMIT=bogus "$bin" phantom pipe -o m4 --size 64x64x48
absent m4
# The render and prep estimates (the 64x64x48 volume itself fits both budgets).
refused "software renderer for a 64x64x48 volume needs 2.3 MiB, this process can use 2.0 MiB" \
  env LEAPCAST_MEMORY_LIMIT=2M $render -o m5.png
absent m5.png
# The estimate follows the backend's parameters: leap fits 3 MiB, leap in bricks does not.
ok env LEAPCAST_MEMORY_LIMIT=3M "$bin" render "$scene" --method leap --size 48x48 -o m5b.png
refused "needs 5.5 MiB, this process can use 3.0 MiB" env LEAPCAST_MEMORY_LIMIT=3M \
  "$bin" render "$scene" --method leap --param layout=bricks --size 48x48 -o m5c.png
absent m5c.png
refused "prep of a 64x64x48 volume needs 1.5 MiB, this process can use 1.0 MiB" \
  env LEAPCAST_MEMORY_LIMIT=1M "$bin" prep ph/pipe.nrrd -o m6
absent m6
printf 'NRRD0004\ntype: short\ndimension: 3\nsizes: 2048 2048 2048\nencoding: raw\nendian: little\ndata file: huge.raw\n\n' >huge.nhdr
head -c 262144 /dev/zero >huge.raw
run env LEAPCAST_MEMORY_LIMIT=4G prlimit --as=6000000000 "$bin" info huge.nhdr
[ "$rc" -eq 2 ] || fail "huge NRRD header: exit $rc ($(cat err.txt))"
[ "$(grep -c '^leapcast: ' err.txt)" -eq 1 ] || fail "huge NRRD header: $(cat err.txt)"

# The colon phantom's size limit is stated, and the size it names works.
refused "must be at least" "$bin" phantom colon -o c1 --size 128x128x96
absent c1
suggested=$(sed -n 's/.*(e\.g\. \([0-9x]*\)).*/\1/p' err.txt)
[ -n "$suggested" ] || fail "no size suggested: $(cat err.txt)"
ok "$bin" phantom colon -o c2 --size "$suggested"

# A band-limited phantom records its PSF; a bad PSF is refused and leaves nothing behind.
ok "$bin" phantom pipe -o psf --size 64x64x48 --scanner-psf spacing
grep -q '"scanner_psf_fwhm_mm"' psf/pipe.json || fail "no scanner_psf_fwhm_mm in the sidecar"
refused "--scanner-psf" "$bin" phantom pipe -o psf2 --size 64x64x48 --scanner-psf 0.5,x,1
absent psf2
# A scene that resamples renders (the session resamples before it builds Ds).
sed 's/"effects": *{/"effects": {"resample_mm": 0.5, /' ph/scene.json >ph/resampled.json
grep -q resample_mm ph/resampled.json || fail "could not add resample_mm to the scene"
ok "$bin" render ph/resampled.json --size 32x32 -o resampled.png

# A render that does not leap does not read the scene's Ds (docs/preprocessing.md); one that
# leaps still refuses a Ds file that is not there.
python3 -c "import json,sys; s=json.load(open(sys.argv[1])); s['distance_field']='missing.ds.nrrd'; json.dump(s, open('ph/no_ds.scene.json','w'))" "$scene"
ok "$bin" render ph/no_ds.scene.json --method pure --size 16x16 -o no_ds.png
refused "missing.ds.nrrd" "$bin" render ph/no_ds.scene.json --method leap --size 16x16 -o no_ds_leap.png

# The grid cache (docs/preprocessing.md): the first render keeps the renderer's grids beside the
# prep cache, later ones map them (and leave the scene's Ds unread); the image never changes, and
# a corrupt or truncated file is rebuilt with one note.
ok "$bin" prep ph/pipe.nrrd
gscene=ph/pipe.scene.json
grender="$bin render $gscene --method leap --size 40x40"
ok env LEAPCAST_GRID_CACHE=off $grender -o g0.png
absent ph/pipe.records.grid
ok env LEAPCAST_GRID_CACHE=on $grender -o g1.png
for f in records cellmax dsunits fieldcheck; do [ -f ph/pipe.$f.grid ] || fail "no $f grid kept"; done
ok env LEAPCAST_GRID_CACHE=on $grender -o g2.png --stats g2.json
grep -q '"grid_cache_ds": 1' g2.json || fail "the Ds units were not mapped: $(cat g2.json)"
grep -q '"grid_cache_volume": 1' g2.json || fail "the records were not mapped"
ok env LEAPCAST_GRID_CACHE=on "$bin" render "$gscene" --method pure --size 40x40 -o g2p.png
printf 'X' | dd of=ph/pipe.records.grid bs=1 seek=9000 conv=notrunc 2>/dev/null
truncate -s 5000 ph/pipe.dsunits.grid
ok env LEAPCAST_GRID_CACHE=on $grender -o g3.png
grep -q 'pipe.records.grid: .*corrupt.*rebuilding' err.txt || fail "no note on the corrupt file: $(cat err.txt)"
grep -q 'pipe.dsunits.grid: .*truncated.*rebuilding' err.txt || fail "no note on the truncated file: $(cat err.txt)"
ok env LEAPCAST_GRID_CACHE=on $grender -o g4.png
if grep -q 'grid' err.txt; then fail "a rebuilt grid cache was rejected again: $(cat err.txt)"; fi
for g in g1 g2 g2p g3 g4; do cmp -s g0.png $g.png || fail "$g.png differs from the render without a grid cache"; done
# The phantom's scene names no Ds: the prep cache's is found by the volume and left unread too.
ok env LEAPCAST_GRID_CACHE=on "$bin" render "$scene" --method leap --size 40x40 -o g6.png --stats g6.json
grep -q '"grid_cache_ds": 1' g6.json || fail "the prep cache's Ds units were not mapped"
grep -q '"leap_check_ms": 0.0' g6.json || fail "the kept field check was not used"
ok env LEAPCAST_GRID_CACHE=off "$bin" render "$scene" --method leap --size 40x40 -o g7.png
cmp -s g6.png g7.png || fail "g6.png differs from the render without a grid cache"
refused "LEAPCAST_GRID_CACHE" env LEAPCAST_GRID_CACHE=bogus $grender -o g5.png
absent g5.png
# prep writes the grid cache itself (the pipe is below the size rule, so only when asked): the
# first render after it maps every file and writes or replaces none (rename makes a new inode).
rm -f ph/pipe.*.grid
ok "$bin" prep ph/pipe.nrrd
absent ph/pipe.records.grid
ok env LEAPCAST_GRID_CACHE=on "$bin" prep ph/pipe.nrrd
grep -q '^grid cache: 5 files' out.txt || fail "prep did not report its grid cache: $(cat out.txt)"
for f in records cellmax dsunits fieldcheck celldist-bricks-424; do
  [ -f ph/pipe.$f.grid ] || fail "prep kept no $f grid"
done
kept=$(stat -c '%n %i %s %Y' ph/pipe.*.grid)
ok env LEAPCAST_GRID_CACHE=on $grender -o g8.png --stats g8.json
grep -q '"grid_cache_volume": 1' g8.json || fail "the records prep wrote were not mapped"
grep -q '"grid_cache_ds": 1' g8.json || fail "the Ds units prep wrote were not mapped"
[ "$kept" = "$(stat -c '%n %i %s %Y' ph/pipe.*.grid)" ] || fail "the first render after prep wrote grid files"
cmp -s g0.png g8.png || fail "g8.png differs from the render without a grid cache"
# So does `phantom --prep`, for the scene it writes.
ok env LEAPCAST_GRID_CACHE=on "$bin" phantom pipe -o phg --size 64x64x48 --prep
grep -q '^grid cache: 5 files' out.txt || fail "phantom --prep did not report its grid cache: $(cat out.txt)"
kept=$(stat -c '%n %i %s %Y' phg/pipe.*.grid)
ok env LEAPCAST_GRID_CACHE=on "$bin" render phg/scene.json --method leap --size 40x40 -o g9.png --stats g9.json
grep -q '"grid_cache_volume": 1' g9.json || fail "the records phantom --prep wrote were not mapped"
[ "$kept" = "$(stat -c '%n %i %s %Y' phg/pipe.*.grid)" ] || fail "the first render after phantom --prep wrote grid files"
ok env LEAPCAST_GRID_CACHE=off "$bin" render phg/scene.json --method leap --size 40x40 -o g10.png
cmp -s g9.png g10.png || fail "g9.png differs from the render without a grid cache"
# The memory check counts no grid that will be mapped: 2 MiB is enough with the files, not without.
ok env LEAPCAST_MEMORY_LIMIT=2M LEAPCAST_GRID_CACHE=on "$bin" render phg/scene.json --method leap --size 40x40 -o g11.png
refused "the software renderer" env LEAPCAST_MEMORY_LIMIT=2M LEAPCAST_GRID_CACHE=off "$bin" render phg/scene.json --method leap --size 40x40 -o g12.png
absent g12.png
# A render that finds the files missing streams them onto the cache and maps them, so the check
# counts nothing for them then either (the deferred Ds it may load counts its 4 bytes).
rm -f phg/pipe.*.grid
ok env LEAPCAST_MEMORY_LIMIT=2M LEAPCAST_GRID_CACHE=on "$bin" render phg/scene.json --method leap --size 40x40 -o g13.png --stats g13.json
grep -q '"grid_cache_volume": 1' g13.json || fail "the records built by the render were not mapped"
for f in records cellmax dsunits fieldcheck celldist-bricks-424; do
  [ -f phg/pipe.$f.grid ] || fail "the render kept no $f grid"
done
cmp -s g9.png g13.png || fail "g13.png differs from the render of the grids phantom --prep wrote"

# prep --out DIR puts the grid cache beside the prep cache it writes there, which is where a
# render of the scene it writes looks for it: the volume's folder gets none.
rm -f ph/pipe.*.grid
ok env LEAPCAST_GRID_CACHE=on "$bin" prep ph/pipe.nrrd --out pout
grep -q '^grid cache: 5 files' out.txt || fail "prep --out did not report its grid cache: $(cat out.txt)"
for f in records cellmax dsunits fieldcheck celldist-bricks-424; do
  [ -f pout/pipe.$f.grid ] || fail "prep --out kept no $f grid"
done
kept=$(stat -c '%n %i %s %Y' pout/pipe.*.grid)
ok env LEAPCAST_GRID_CACHE=on "$bin" render pout/pipe.scene.json --method leap --size 40x40 -o g14.png --stats g14.json
grep -q '"grid_cache_volume": 1' g14.json || fail "the records prep --out wrote were not mapped"
grep -q '"grid_cache_ds": 1' g14.json || fail "the Ds units prep --out wrote were not mapped"
[ "$kept" = "$(stat -c '%n %i %s %Y' pout/pipe.*.grid)" ] || fail "the first render after prep --out wrote grid files"
for f in ph/pipe.*.grid; do absent "$f"; done
cmp -s g0.png g14.png || fail "g14.png differs from the render without a grid cache"

no_temps
echo "cli_outputs_test: all passed"
