/*
 * SocketCAN backend: raw CAN_RAW sockets on a named interface.  The only file of the
 * simulator that includes <linux/can.h>.
 *
 * Each port is its own socket: the kernel loops frames back to the other sockets on the
 * interface (CAN_RAW_LOOPBACK, on by default) but not to the sender (CAN_RAW_RECV_OWN_MSGS
 * off), which is exactly the in-process backend's broadcast rule; frames of other processes
 * and of cansend arrive the same way.  A separate monitor socket sees every frame for the log.
 */
#define _GNU_SOURCE
#include "sim_bus.h"
#include "sim_err.h"

#include <errno.h>
#include <fcntl.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/raw.h>

static int open_socket(const sim_bus *bus, const char *what)
{
    int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd < 0) {
        int e = errno;
        if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT) {
            sim_err("--can %s: this kernel has no SocketCAN support (socket(AF_CAN) failed: %s).",
                    bus->iface, strerror(e));
            sim_err_hint("  Run without --can to use the in-process bus, or use a kernel with "
                         "CONFIG_CAN and the vcan module (docs/simulator.md, \"SocketCAN\").\n");
        } else {
            sim_err("--can %s: cannot open a CAN socket for the %s: %s", bus->iface, what,
                    strerror(e));
        }
        return -1;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    /* sim_bus_socketcan_open checked that the name fits IFNAMSIZ */
    memcpy(ifr.ifr_name, bus->iface, strnlen(bus->iface, IFNAMSIZ - 1));
    if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
        int e = errno;
        sim_err("--can %s: no such CAN interface (%s).", bus->iface, strerror(e));
        sim_err_hint("  Create a virtual one: ip link add dev %s type vcan && ip link set up %s\n",
                     bus->iface, bus->iface);
        close(fd);
        return -1;
    }
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        int e = errno;
        sim_err("--can %s: bind failed for the %s: %s", bus->iface, what, strerror(e));
        close(fd);
        return -1;
    }
    int flags = fcntl(fd, F_GETFL, 0);
    if (flags < 0 || fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) {
        sim_err("--can %s: cannot make the socket non-blocking: %s", bus->iface,
                strerror(errno));
        close(fd);
        return -1;
    }
    return fd;
}

static int sc_attach(sim_bus *bus, lm_hal_port *port)
{
    port->fd = open_socket(bus, port->name);
    return port->fd < 0 ? -1 : 0;
}

static bool sc_send(sim_bus *bus, lm_hal_port *port, const lm_can_frame *f)
{
    (void)bus;
    if (f->id > LM_CAN_ID_MAX || f->dlc > LM_CAN_DLC_MAX) {
        return false;
    }
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = f->id;
    cf.can_dlc = f->dlc;
    memcpy(cf.data, f->data, f->dlc);
    /* ENOBUFS (the interface's tx queue is full) or EAGAIN: dropped, counted by the HAL */
    ssize_t n = write(port->fd, &cf, sizeof cf);
    return n == (ssize_t)sizeof cf;
}

static bool read_frame(int fd, lm_can_frame *f)
{
    for (;;) {
        struct can_frame cf;
        ssize_t n = read(fd, &cf, sizeof cf);
        if (n != (ssize_t)sizeof cf) {
            return false;
        }
        /* Extended, remote and error frames are not part of the protocol: skip them. */
        if ((cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0u ||
            cf.can_dlc > LM_CAN_DLC_MAX) {
            continue;
        }
        f->id = (uint16_t)(cf.can_id & CAN_SFF_MASK);
        f->dlc = cf.can_dlc;
        memset(f->data, 0, sizeof f->data);
        memcpy(f->data, cf.data, cf.can_dlc);
        return true;
    }
}

static bool sc_receive(sim_bus *bus, lm_hal_port *port, lm_can_frame *f)
{
    (void)bus;
    return read_frame(port->fd, f);
}

static bool sc_monitor(sim_bus *bus, lm_can_frame *f)
{
    return read_frame(bus->monitor_fd, f);
}

static void sc_close(sim_bus *bus)
{
    for (int i = 0; i < bus->ports; i++) {
        if (bus->port[i].fd >= 0) {
            close(bus->port[i].fd);
            bus->port[i].fd = -1;
        }
    }
    if (bus->monitor_fd >= 0) {
        close(bus->monitor_fd);
        bus->monitor_fd = -1;
    }
}

static const sim_bus_api socketcan_api = {
    .name = "SocketCAN",
    .attach = sc_attach,
    .send = sc_send,
    .receive = sc_receive,
    .monitor = sc_monitor,
    .close = sc_close,
};

int sim_bus_socketcan_open(sim_bus *bus, const char *iface)
{
    memset(bus, 0, sizeof *bus);
    bus->api = &socketcan_api;
    bus->monitor_fd = -1;
    snprintf(bus->iface, sizeof bus->iface, "%s", iface);
    if (strlen(iface) >= IFNAMSIZ) {
        sim_err("--can %s: interface name longer than %d characters", iface, IFNAMSIZ - 1);
        return -1;
    }
    bus->monitor_fd = open_socket(bus, "monitor");
    if (bus->monitor_fd < 0) {
        return -1;
    }
    /* A large receive buffer for the monitor: it is drained once per simulation step. */
    int rcvbuf = 1 << 20;
    (void)setsockopt(bus->monitor_fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    return 0;
}
