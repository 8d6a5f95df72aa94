"""Independent readers of what `./arm demo --view` produces: its MCAP file (the mcap package,
and Google's protobuf runtime built from the schemas the file carries, not the Foxglove SDK) and
its live Foxglove WebSocket server (a client of RFC 6455 on the standard library)."""
import base64
import hashlib
import json
import os
import socket
import struct


def protobuf_class(name, file_descriptor_set):
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
    pool = descriptor_pool.DescriptorPool()
    for f in descriptor_pb2.FileDescriptorSet.FromString(file_descriptor_set).file:
        pool.Add(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(name))


def read_view(path):
    """{topic: [(log_time ns, message)]} and {topic: schema name}, by the mcap reader."""
    from mcap.reader import make_reader
    out, schemas, classes = {}, {}, {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            schemas[channel.topic] = schema.name if schema else channel.message_encoding
            if channel.message_encoding == "json":
                decoded = json.loads(message.data)
            else:
                if schema.id not in classes:
                    classes[schema.id] = protobuf_class(schema.name, schema.data)
                decoded = classes[schema.id].FromString(message.data)
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out, schemas



class WebSocketClient:
    """The client side of RFC 6455, just enough for the Foxglove WebSocket protocol."""

    def __init__(self, port, subprotocol="foxglove.sdk.v1", timeout=10.0):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
                           f"Sec-WebSocket-Protocol: {subprotocol}\r\n\r\n").encode())
        head = b""
        while b"\r\n\r\n" not in head:
            head += self.sock.recv(1)
        accept = base64.b64encode(hashlib.sha1((key + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11").encode())
                                  .digest()).decode()
        assert head.startswith(b"HTTP/1.1 101") and accept.encode() in head, head

    def exact(self, n):
        data = b""
        while len(data) < n:
            chunk = self.sock.recv(n - len(data))
            if not chunk:
                raise ConnectionError("the server closed the connection")
            data += chunk
        return data

    def receive(self):
        """(opcode, payload) of the next frame from the server (unmasked)."""
        b0, b1 = self.exact(2)
        size = b1 & 0x7F
        if size == 126:
            size, = struct.unpack(">H", self.exact(2))
        elif size == 127:
            size, = struct.unpack(">Q", self.exact(8))
        return b0 & 0x0F, self.exact(size)

    def send_text(self, text):
        data, mask = text.encode(), os.urandom(4)
        head = bytes([0x81]) + (bytes([0x80 | len(data)]) if len(data) < 126 else
                                bytes([0x80 | 126]) + struct.pack(">H", len(data)))
        self.sock.sendall(head + mask + bytes(c ^ mask[i % 4] for i, c in enumerate(data)))

    def close(self):
        self.sock.close()
