"""The codec layer: ROS 2 messages and MCAP records as bytes, below the live pipeline and the file layer.

It turns numbers into the bytes of a message or a record and back; it knows nothing of files, bags, the
live pipeline or rclpy (``test/codec/test_layering.py``). ``io/`` writes and reads files with it, the node
(``ros/wire.py``) and the live pipeline's output encoder (``live/emission_cdr.py``) encode and decode messages
with it.

Modules:
    cdr: the vectorised CDR (XCDR1, little endian) codec of fixed-layout messages, and the offsets of the
        encapsulation and of a std_msgs/Header, written once.
    acceleration: the one table of acceleration message types, and the one input decoder (stamp and 3-axis
        acceleration from raw CDR) that the node and the bag reader share.
    mcap_records: the MCAP opcodes (the ``mcap`` library's ``Opcode``), magic and record layouts used by the
        file writer, the index reader and their errors.
"""
