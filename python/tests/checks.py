"""The check helpers of the Python module's tests: each check prints one line and counts a failure;
exit_code() ends the script with 1 if any failed."""
failures = 0


def check(ok, what, got, want):
    global failures
    print(f"{'ok' if ok else 'FAIL':4} {what:64} got {got} want {want}")
    if not ok:
        failures += 1


def raises(kind, f):
    """True when f() raises `kind`; another exception is printed and counts as not raised."""
    try:
        f()
    except kind:
        return True
    except Exception as e:  # the wrong kind of error
        print("   raised", type(e).__name__, e)
    return False


def exit_code(name):
    print(f"{name}: " + ("OK" if failures == 0 else f"{failures} FAILED"))
    return 1 if failures else 0
