"""MCAP bags in rosbag2 Jazzy's layout, without ROS: writer, reader, recovery, info, export.

The nodes (arm_control.nodes.bag_recorder / bag_player) are thin adapters around these.
"""
from arm_control.bag.metadata import BagError, TopicInfo
from arm_control.bag.qos import OfferedQoS
from arm_control.bag.reader import BagReader
from arm_control.bag.writer import BagWriter

__all__ = ["BagError", "BagReader", "BagWriter", "OfferedQoS", "TopicInfo"]
