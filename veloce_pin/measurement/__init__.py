"""Measurements: the log schema (logs) with its readers (readers: format detection, text, FloBaRoID .npz;
rosbag: ROS 1/2 bags and MCAP; mapping: --map and --joints), segments, filtering and derivatives on time
stamps, and the one signal pipeline (signals)."""
