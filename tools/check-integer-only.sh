#!/bin/sh
# check-integer-only.sh OBJDUMP OBJECT... - fails when ARM objects hold floating point.
#
# The per-sample path must be integer-only so that every ABI gives the same bits. Integer
# NEON is allowed; this disassembles each object (aarch64 or 32-bit ARM) and rejects
# floating-point arithmetic, conversions and compares, and calls to the soft-float or
# libm routines that stand for them. Register-to-register moves (fmov, vmov, even when
# the disassembler names a float type) only copy bits and are allowed; a float
# immediate is not.
# Exit status: 0 clean, 1 floating point found (each instruction listed), 2 cannot check.
set -u
if [ $# -lt 2 ]; then
    echo "usage: check-integer-only.sh OBJDUMP OBJECT..." >&2
    exit 2
fi
objdump=$1
shift
status=0
for obj in "$@"; do
    if [ ! -f "$obj" ]; then
        echo "check-integer-only: $obj: no such object" >&2
        exit 2
    fi
    arch=$("$objdump" -f "$obj" 2>/dev/null | sed -n 's/^architecture: \([^,]*\).*/\1/p')
    case $arch in
        aarch64*) isa=a64 ;;
        arm*) isa=a32 ;;
        *)
            echo "check-integer-only: $obj: not an ARM object (objdump says '${arch:-nothing}'; wrong objdump?)" >&2
            exit 2 ;;
    esac
    # -r: calls to external routines appear as relocations naming them
    if ! listing=$("$objdump" -dr --no-show-raw-insn "$obj" 2>&1); then
        echo "check-integer-only: $obj: $objdump failed: $listing" >&2
        exit 2
    fi
    printf '%s\n' "$listing" | awk -v isa="$isa" -v obj="$obj" '
        function flag(what) {
            printf "check-integer-only: %s: floating-point %s in %s: %s\n", obj, what, fn, line
            found++
        }
        /^[0-9a-f]+ <.*>:$/ { fn = $2; gsub(/[<>:]/, "", fn); next }
        # relocation lines: "   1c: R_AARCH64_CALL26  __addsf3"
        /^[ \t]+[0-9a-f]+: R_/ {
            sym = $3; sub(/[+-]0x[0-9a-f]+$/, "", sym); line = $0; sub(/^[ \t]+/, "", line)
            if (sym ~ /^__aeabi_(f|d|cf|cd|h2f|f2h|[u]?[il]2[fd])/ ||
                sym ~ /^__(add|sub|mul|div|neg|pow)[sdtxh]f[23]$/ ||
                sym ~ /^__(float|floatun)[sdt]i[sdtxh]f$/ || sym ~ /^__fix(uns)?[sdtxh]f[sdt]i$/ ||
                sym ~ /^__(extend|trunc)[sdtxh]f[sdtxh]f2$/ ||
                sym ~ /^__(eq|ne|lt|le|gt|ge|un|cmp)[sdtxh]f2$/ ||
                sym ~ /^(sqrt|cbrt|exp|exp2|expm1|log|log2|log10|log1p|pow|hypot|sin|cos|tan|asin|acos|atan|atan2|floor|ceil|round|lround|llround|trunc|rint|lrint|nearbyint|fmod|frexp|ldexp|modf|fabs|fma)[fl]?$/)
                flag("routine call")
            next
        }
        /^[ \t]+[0-9a-f]+:\t/ {
            n++
            line = $0; sub(/^[ \t]+/, "", line)
            split(line, part, "\t"); m = part[2]; ops = part[3]
            if (isa == "a64") {
                # every A64 floating-point instruction starts with f (integer ones never
                # do), plus the conversions from integers and to and from bfloat16
                if (m ~ /^f/ && !(m == "fmov" && ops !~ /#/))
                    flag("instruction")
                else if (m ~ /^[su]cvtf$/ || m ~ /^bf(cvt|dot|mmla|mlal)/)
                    flag("instruction")
            } else {
                # VFP and NEON: a float element type, or an operation that only exists for
                # floats (conversions, compares setting FPSCR flags, square roots, ...);
                # vmov.f64 between registers is how a D register is copied, bits unchanged
                if (m ~ /^vmov/ && ops !~ /#/)
                    next
                if (m ~ /\.f(16|32|64)/ || m ~ /^vcvt/ || m ~ /^vcmpe?(\.|$)/ ||
                    m ~ /^v(sqrt|div|nmul|nmla|nmls|fma|fms|fnma|fnms|rint)/ ||
                    m ~ /^vm(rs|sr)$/ || m ~ /^bf/)
                    flag("instruction")
            }
        }
        END {
            if (!n) {
                printf "check-integer-only: %s: no instructions found\n", obj
                exit 2
            }
            exit found ? 1 : 0
        }'
    rc=$?
    [ $rc -eq 2 ] && exit 2
    [ $rc -ne 0 ] && status=1
done
exit $status
