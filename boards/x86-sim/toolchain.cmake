# The desktop simulation board: the host's own compiler and libraries (x86-64 Debian), the
# kiosk drawing into a window or into files instead of a panel.
set(CMAKE_C_COMPILER gcc)
set(CMAKE_LIBRARY_ARCHITECTURE x86_64-linux-gnu)
