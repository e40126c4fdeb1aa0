# formation_bridge's libraries (docs/DESIGN.md "Processes and data flow"): the serial protocol, the
# (v, ω) calibration and the watchdog as pure cores; the serial port; the
# live objects for the command side (TruckLink) and the camera (CameraPublisher).
omniform_library(bridge
  SOURCES
    truck_protocol.cc
    drive_calibration.cc
    command_watchdog.cc
    serial_port.cc
    truck_link.cc
    camera_publisher.cc
  DEPS omniform::config omniform::agents omniform::messages omniform::vision ${OpenCV_LIBS})
