#!/usr/bin/env python3
"""A TCP proxy on loopback that holds every chunk DELAY_MS before passing it on, in each direction
(a network with a round trip of 2 * DELAY_MS; bandwidth is not limited). Each chunk is sent
DELAY_MS after it was read, in the order read; the end of a stream is passed on as late as its data.
Used by scripts/bench-latency for the page through a slow network. Python 3.11, stdlib only.
Usage: scripts/delay-proxy.py LISTEN_PORT TARGET_PORT DELAY_MS
(LISTEN_PORT 0 takes a free port; the proxy prints "listening on http://127.0.0.1:PORT" once it
accepts connections.)"""
import asyncio
import sys

HOST = "127.0.0.1"


async def forward(reader, writer, delay):
    """Copies reader to writer, each chunk delay seconds after it was read; closes writer at the end."""
    loop = asyncio.get_running_loop()
    held = asyncio.Queue()  # (when to send, chunk); b"" is the end of the stream

    async def send():
        try:
            while True:
                due, chunk = await held.get()
                await asyncio.sleep(max(0.0, due - loop.time()))
                if not chunk:
                    return
                writer.write(chunk)
                await writer.drain()
        finally:
            writer.close()

    sender = asyncio.create_task(send())
    try:
        while True:
            chunk = await reader.read(65536)
            await held.put((loop.time() + delay, chunk))
            if not chunk:
                break
    except ConnectionError:
        await held.put((loop.time() + delay, b""))
    await sender


async def serve(listen_port, target_port, delay):
    async def connection(client_reader, client_writer):
        try:
            server_reader, server_writer = await asyncio.open_connection(HOST, target_port)
        except OSError:
            client_writer.close()
            return
        await asyncio.gather(
            forward(client_reader, server_writer, delay),
            forward(server_reader, client_writer, delay),
            return_exceptions=True,
        )

    server = await asyncio.start_server(connection, HOST, listen_port)
    port = server.sockets[0].getsockname()[1]
    print(f"listening on http://{HOST}:{port}", flush=True)
    async with server:
        await server.serve_forever()


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: delay-proxy.py LISTEN_PORT TARGET_PORT DELAY_MS")
    listen_port, target_port, delay_ms = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
    try:
        asyncio.run(serve(listen_port, target_port, delay_ms / 1000))
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
