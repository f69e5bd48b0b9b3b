#!/usr/bin/env python3
"""Runs a command inside a session keyring of its own that holds a secret key, as a grader started
from a console login, `su -l`, `runuser` or a systemd service runs inside one (and as an
instructor's Kerberos, AFS or ecryptfs keys sit there).

  keyring.py SECRET -- COMMAND...

The key is a "user" key named rt-instructor-secret whose payload is SECRET. Exit status: the
command's; 77 when this kernel has no keyrings (keyctl fails).
"""
import ctypes
import os
import sys

KEYCTL_JOIN_SESSION_KEYRING = 1
KEY_SPEC_SESSION_KEYRING = -3
SYS_ADD_KEY, SYS_KEYCTL = {"x86_64": (248, 250), "aarch64": (217, 219)}[os.uname().machine]


def main():
    if len(sys.argv) < 4 or sys.argv[2] != "--":
        sys.exit(__doc__)
    secret, command = sys.argv[1].encode(), sys.argv[3:]
    libc = ctypes.CDLL(None, use_errno=True)
    libc.syscall.restype = ctypes.c_long
    if libc.syscall(SYS_KEYCTL, KEYCTL_JOIN_SESSION_KEYRING, b"rt-grade-test") < 0:
        print(f"skipped: keyctl: {os.strerror(ctypes.get_errno())}")
        sys.exit(77)
    key = libc.syscall(SYS_ADD_KEY, b"user", b"rt-instructor-secret", secret, ctypes.c_size_t(len(secret)),
                       ctypes.c_int(KEY_SPEC_SESSION_KEYRING))
    if key < 0:
        print(f"skipped: add_key: {os.strerror(ctypes.get_errno())}")
        sys.exit(77)
    os.execvp(command[0], command)


if __name__ == "__main__":
    main()
