// The small bash workers of test_external_worker.cpp, kept out of moc's way.
// Answers every task; the image's file name picks a misbehaviour: hang, garbage, wrongid, hugeid
// (2^64 - 1), deep (100000 nested brackets), nokeys, shape, fail, chatty (3 MB on stderr first), nomask, badmask, crash. $2 is a mask PNG to copy for "segment", $3 a wrong-size one.
extern const char* const kAnswering;
const char* const kAnswering = R"(read -r hello || exit 2
echo "starting" >&2
echo '{"ready": {"name": "test-worker", "version": "0.1", "kind": "'"$1"'"}}'
lm=$(for i in $(seq 0 20); do printf '[%d.5,%d],' $((10+i)) $((20+2*i)); done); lm="[${lm%,}]"
while read -r line; do
  [[ $line =~ \"id\":([0-9]+) ]] && id=${BASH_REMATCH[1]}
  [[ $line =~ \"image\":\"([^\"]*)\" ]] && image=${BASH_REMATCH[1]}
  echo "request $id for $image" >&2
  case "${image##*/}" in
    *hang*) sleep 30 ;;
    *crash*) echo "out of GPU memory" >&2; exit 1 ;;
    *garbage*) echo "Traceback (most recent call last): oops"; continue ;;
    *wrongid*) echo "{\"id\": $((id+5)), \"ok\": true, \"hands\": []}"; continue ;;
    *hugeid*) echo '{"id": 18446744073709551615, "ok": true, "hands": []}'; continue ;;
    *deep*) head -c 100000 /dev/zero | tr '\0' '['; head -c 100000 /dev/zero | tr '\0' ']'; echo; continue ;;
    *nokeys*) echo "{\"id\": $id, \"ok\": true}"; continue ;;
    *shape*) echo "{\"id\": $id, \"ok\": true, \"hands\": [{\"side\": \"right\", \"score\": 0.9, \"landmarks\": [[1,2],[3,4]]}], \"pose\": [[1,0,0],[0,1,0]], \"mask\": 7}"; continue ;;
    *chatty*) head -c 3000000 /dev/zero | tr '\0' 'x' >&2; echo >&2 ;;
    *fail*) echo "{\"id\": $id, \"ok\": false, \"error\": \"no object in view\"}"; continue ;;
  esac
  if [[ $line =~ \"task\":\"segment\" ]]; then
    [[ $line =~ \"out_mask\":\"([^\"]*)\" ]] && out=${BASH_REMATCH[1]}
    case "${image##*/}" in
      *nomask*) out="$out.not-there" ;;
      *badmask*) cp "$3" "$out" ;;
      *) cp "$2" "$out" ;;
    esac
    echo "{\"id\": $id, \"ok\": true, \"mask\": \"$out\"}"
  elif [[ $line =~ \"task\":\"estimate_pose\" ]]; then
    echo "{\"id\": $id, \"ok\": true, \"pose\": [[0,-1,0,0.1],[1,0,0,0.2],[0,0,1,0.7],[0,0,0,1]]}"
  else
    echo ""
    echo "{\"id\": $id, \"ok\": true, \"hands\": [{\"side\": \"right\", \"score\": 0.93, \"landmarks\": $lm}]}"
  fi
done
)";

// Answers the first request and crashes on the second (every process it is restarted as).
extern const char* const kCrashing;
const char* const kCrashing = R"(read -r hello || exit 2
echo '{"ready": {"name": "crasher", "version": "1", "kind": "hand_landmarker"}}'
n=0
while read -r line; do
  [[ $line =~ \"id\":([0-9]+) ]] && id=${BASH_REMATCH[1]}
  n=$((n+1))
  if [ $n -eq 2 ]; then echo "segmentation fault in model" >&2; exit 1; fi
  echo "{\"id\": $id, \"ok\": true, \"hands\": []}"
done
)";

// Shakes hands, then crashes on every request.
extern const char* const kAlwaysCrashing;
const char* const kAlwaysCrashing = R"(read -r hello || exit 2
echo '{"ready": {"name": "crasher", "version": "1", "kind": "hand_landmarker"}}'
read -r line
echo "cannot allocate tensor" >&2
exit 1
)";

// Never answers the handshake.
extern const char* const kMute;
const char* const kMute = "read -r hello\nsleep 30\n";
// Dies at once.
extern const char* const kDead;
const char* const kDead = "echo 'cannot load weights' >&2\nexit 3\n";

// Answers hand requests; the image's name picks a flood: "forever" writes stderr without end
// (never answering), "flood" writes 100 MB on stderr then answers, "hugeline" prints a
// 70 MB line on stdout (longer than any answer may be) then answers.
extern const char* const kFlooding;
const char* const kFlooding = R"(read -r hello || exit 2
echo '{"ready": {"name": "flooder", "version": "1", "kind": "hand_landmarker"}}'
while read -r line; do
  [[ $line =~ \"id\":([0-9]+) ]] && id=${BASH_REMATCH[1]}
  [[ $line =~ \"image\":\"([^\"]*)\" ]] && image=${BASH_REMATCH[1]}
  case "${image##*/}" in
    *forever*) yes 'stderr without end' >&2 ;;
    *flood*) head -c 100000000 /dev/zero | tr '\0' 'y' >&2; echo >&2 ;;
    *hugeline*) head -c 70000000 /dev/zero | tr '\0' 'z'; echo ;;
  esac
  echo "{\"id\": $id, \"ok\": true, \"hands\": []}"
done
)";
