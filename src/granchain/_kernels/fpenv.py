"""Floating-point environment: flush subnormal numbers to zero inside kernels.

Ahead of a wave front an explicit scheme leaves every bead an exponentially small
displacement that decays through the subnormal range (below 2.2e-308) before it reaches
exactly zero. Arithmetic on subnormals costs ~100x a normal operation on x86, so a chain
whose precursor sits in that range runs several times slower. Kernels therefore set the
x86 MXCSR flags FTZ (flush results to zero) and DAZ (read subnormal inputs as zero) on
entry and restore the caller's flags on exit. The physics is unaffected: only numbers
below 2.2e-308 (metres, m/s, ...) become exact zeros, and the result stays deterministic.

On processors other than x86-64 the two functions are no-ops (IEEE subnormals are kept).
"""

import platform

from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

IS_X86_64 = platform.machine().lower() in ("x86_64", "amd64")

_FTZ_DAZ = 0x8040  # bit 15 flush-to-zero, bit 6 denormals-are-zero


def _mxcsr_fn(builder, name):
    fnty = ir.FunctionType(ir.VoidType(), [ir.IntType(8).as_pointer()])
    return cgutils.get_or_insert_function(builder.module, fnty, name)


if IS_X86_64:

    @intrinsic
    def enter_flush_to_zero(typingctx, enable):
        """Set FTZ|DAZ when ``enable`` is true; return the previous MXCSR value."""
        sig = types.uint32(types.boolean)

        def codegen(context, builder, signature, args):
            i32 = ir.IntType(32)
            slot = cgutils.alloca_once(builder, i32)
            ptr = builder.bitcast(slot, ir.IntType(8).as_pointer())
            builder.call(_mxcsr_fn(builder, "llvm.x86.sse.stmxcsr"), [ptr])
            old = builder.load(slot)
            flags = builder.select(args[0], ir.Constant(i32, _FTZ_DAZ), ir.Constant(i32, 0))
            builder.store(builder.or_(old, flags), slot)
            builder.call(_mxcsr_fn(builder, "llvm.x86.sse.ldmxcsr"), [ptr])
            return old

        return sig, codegen

    @intrinsic
    def leave_flush_to_zero(typingctx, old):
        """Restore the MXCSR value returned by :func:`enter_flush_to_zero`."""
        sig = types.void(types.uint32)

        def codegen(context, builder, signature, args):
            slot = cgutils.alloca_once(builder, ir.IntType(32))
            builder.store(args[0], slot)
            ptr = builder.bitcast(slot, ir.IntType(8).as_pointer())
            builder.call(_mxcsr_fn(builder, "llvm.x86.sse.ldmxcsr"), [ptr])
            return context.get_dummy_value()

        return sig, codegen

else:  # pragma: no cover - exercised only off x86-64

    @intrinsic
    def enter_flush_to_zero(typingctx, enable):
        sig = types.uint32(types.boolean)

        def codegen(context, builder, signature, args):
            return ir.Constant(ir.IntType(32), 0)

        return sig, codegen

    @intrinsic
    def leave_flush_to_zero(typingctx, old):
        sig = types.void(types.uint32)

        def codegen(context, builder, signature, args):
            return context.get_dummy_value()

        return sig, codegen
