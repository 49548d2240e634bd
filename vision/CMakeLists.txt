# LED tracker, table calibration, camera capture, synthetic frames (OpenCV stays inside here).
hilstation_library(vision hilstation_controllers ${OpenCV_LIBS})
