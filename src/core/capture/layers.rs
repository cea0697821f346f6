//! A captured frame's layers (Ethernet, Linux cooked, raw IP or BSD loopback; IPv4/IPv6; UDP
//! and TCP) decoded into UDP datagrams and TCP segments, with IP fragments reassembled in a
//! pool bounded by [`FRAGMENT_TIMEOUT_S`]. TCP segments go on to the flows of `tcp` when they
//! are followed. The capture container (pcap blocks, timestamps, a file cut short) is the
//! parent module's; what a datagram or stream carries is not looked at here.

use super::tcp::{Segment, TcpFlows};
use super::{CaptureItem, CaptureStats, FRAGMENT_TIMEOUT_S, UdpDatagram};
use crate::core::sensors::UtcTime;
use etherparse::defrag::{IpDefragPayloadVec, IpDefragPool};
use etherparse::{NetSlice, SlicedPacket, TcpSlice, TransportSlice};
use pcap_parser::Linktype;
use std::net::{IpAddr, SocketAddr};

/// Decodes link, network and transport layers and keeps the fragment pool.
#[derive(Default)]
pub(super) struct Layers {
    pool: Option<IpDefragPool<UtcTime, ()>>,
    latest: UtcTime,
    last_prune: UtcTime,
    /// Datagrams with fragments in the pool, and when their first fragment came.
    open: std::collections::HashMap<(IpAddr, IpAddr, u32), UtcTime>,
    /// The TCP flows, when they are followed.
    tcp: Option<TcpFlows>,
}

impl Layers {
    /// Layers that follow TCP flows when `tcp`, and only count TCP segments otherwise.
    pub(super) fn new(tcp: bool) -> Self {
        Layers {
            tcp: tcp.then(TcpFlows::default),
            ..Layers::default()
        }
    }

    /// The end of the capture: every TCP flow still open is ended (its holes skipped).
    pub(super) fn finish(&mut self, stats: &mut CaptureStats, on_item: &mut impl FnMut(CaptureItem)) {
        if let Some(tcp) = &mut self.tcp {
            tcp.finish(self.latest, &mut stats.tcp, on_item);
        }
    }

    /// The latest capture time seen, for a packet that has none of its own.
    pub(super) fn latest(&self) -> UtcTime {
        self.latest
    }

    /// Datagrams whose fragments are still waiting for the rest.
    pub(super) fn incomplete_datagrams(&self) -> u64 {
        self.open.len() as u64
    }

    pub(super) fn frame(&mut self, link: Linktype, time: UtcTime, data: &[u8], stats: &mut CaptureStats, on_item: &mut impl FnMut(CaptureItem)) {
        self.latest = self.latest.max(time);
        if let Some(tcp) = &mut self.tcp {
            tcp.sweep(time, &mut stats.tcp, on_item);
        }
        let Some(sliced) = slice_link(link, data, stats) else { return };
        let Some(ip) = IpEnds::of(&sliced) else {
            stats.not_udp += 1;
            return;
        };
        if ip.fragmenting {
            self.fragment(&sliced, ip, time, stats, on_item);
            return;
        }
        match &sliced.transport {
            Some(TransportSlice::Udp(udp)) => {
                stats.udp_datagrams += 1;
                on_item(CaptureItem::Udp(UdpDatagram {
                    time,
                    source: SocketAddr::new(ip.source, udp.source_port()),
                    destination: SocketAddr::new(ip.destination, udp.destination_port()),
                    payload: udp.payload().to_vec(),
                }));
            }
            Some(TransportSlice::Tcp(segment)) => {
                stats.not_udp += 1;
                tcp_segment(&mut self.tcp, segment, ip, time, stats, on_item);
            }
            _ => stats.not_udp += 1,
        }
    }

    /// Adds a fragment to the pool, delivers the datagram it completes, and drops fragments older
    /// than [`FRAGMENT_TIMEOUT_S`] so that a damaged capture cannot fill memory.
    fn fragment(&mut self, sliced: &SlicedPacket, ip: IpEnds, time: UtcTime, stats: &mut CaptureStats, on_item: &mut impl FnMut(CaptureItem)) {
        let pool = self.pool.get_or_insert_with(IpDefragPool::new);
        let key = (ip.source, ip.destination, ip.id);
        self.open.entry(key).or_insert(time);
        match pool.process_sliced_packet(sliced, time, ()) {
            Ok(Some(whole)) => {
                self.open.remove(&key);
                if whole.ip_number == etherparse::IpNumber::TCP {
                    stats.not_udp += 1;
                    match TcpSlice::from_slice(&whole.payload) {
                        Ok(segment) => tcp_segment(&mut self.tcp, &segment, ip, time, stats, on_item),
                        Err(_) => stats.undecodable += 1,
                    }
                } else {
                    reassembled(&whole, ip, time, stats, on_item);
                }
                pool.return_buf(whole);
            }
            Ok(None) => {}
            Err(_) => stats.undecodable += 1,
        }
        if time.seconds_since(self.last_prune) > FRAGMENT_TIMEOUT_S {
            let cutoff = time.plus_seconds(-FRAGMENT_TIMEOUT_S);
            pool.retain(|started| *started >= cutoff);
            let before = self.open.len();
            self.open.retain(|_, started| *started >= cutoff);
            stats.incomplete_fragments += (before - self.open.len()) as u64;
            self.last_prune = time;
        }
    }
}

/// The frame's layers from its link type on; `None` (counted in `stats`) when they cannot be read.
fn slice_link<'d>(link: Linktype, data: &'d [u8], stats: &mut CaptureStats) -> Option<SlicedPacket<'d>> {
    let sliced = match link {
        Linktype::ETHERNET => SlicedPacket::from_ethernet(data),
        Linktype::LINUX_SLL => SlicedPacket::from_linux_sll(data),
        // Linux cooked v2 (`tcpdump -i any` today): the protocol first, then 18 bytes to the packet
        Linktype::LINUX_SLL2 => match (data.get(..2), data.get(20..)) {
            (Some([0x08, 0x00] | [0x86, 0xdd]), Some(ip)) => SlicedPacket::from_ip(ip),
            (Some(_), Some(_)) => {
                stats.not_udp += 1;
                return None;
            }
            _ => {
                stats.undecodable += 1;
                return None;
            }
        },
        Linktype::RAW | Linktype::IPV4 | Linktype::IPV6 => SlicedPacket::from_ip(data),
        Linktype::NULL | Linktype::LOOP => {
            // BSD loopback: a 4-byte address family, then IP.
            match data.get(4..) {
                Some(ip) => SlicedPacket::from_ip(ip),
                None => {
                    stats.undecodable += 1;
                    return None;
                }
            }
        }
        _ => {
            stats.unknown_link_records += 1;
            return None;
        }
    };
    match sliced {
        Ok(s) => Some(s),
        Err(_) => {
            stats.undecodable += 1;
            None
        }
    }
}

/// The IP header's addresses, and whether the packet is a fragment (with its datagram's id).
#[derive(Debug, Clone, Copy)]
struct IpEnds {
    source: IpAddr,
    destination: IpAddr,
    fragmenting: bool,
    id: u32,
}

impl IpEnds {
    /// `None` when the packet is not IP.
    fn of(sliced: &SlicedPacket) -> Option<IpEnds> {
        match &sliced.net {
            Some(NetSlice::Ipv4(v4)) => Some(IpEnds {
                source: v4.header().source_addr().into(),
                destination: v4.header().destination_addr().into(),
                fragmenting: v4.header().is_fragmenting_payload(),
                id: v4.header().identification() as u32,
            }),
            Some(NetSlice::Ipv6(v6)) => Some(IpEnds {
                source: v6.header().source_addr().into(),
                destination: v6.header().destination_addr().into(),
                fragmenting: v6.is_payload_fragmented(),
                id: 0,
            }),
            _ => None,
        }
    }
}

/// Hands a TCP segment to the flows, when they are followed.
fn tcp_segment(tcp: &mut Option<TcpFlows>, segment: &TcpSlice, ip: IpEnds, time: UtcTime, stats: &mut CaptureStats, on_item: &mut impl FnMut(CaptureItem)) {
    let Some(tcp) = tcp else { return };
    let seg = Segment {
        time,
        source: SocketAddr::new(ip.source, segment.source_port()),
        destination: SocketAddr::new(ip.destination, segment.destination_port()),
        seq: segment.sequence_number(),
        syn: segment.syn(),
        fin: segment.fin(),
        rst: segment.rst(),
        payload: segment.payload(),
    };
    tcp.segment(seg, &mut stats.tcp, on_item);
}

/// Delivers a datagram rebuilt from fragments, when it is UDP.
fn reassembled(whole: &IpDefragPayloadVec, ip: IpEnds, time: UtcTime, stats: &mut CaptureStats, on_item: &mut impl FnMut(CaptureItem)) {
    if whole.ip_number != etherparse::IpNumber::UDP {
        stats.not_udp += 1;
        return;
    }
    match etherparse::UdpSlice::from_slice(&whole.payload) {
        Ok(udp) => {
            stats.udp_datagrams += 1;
            stats.reassembled += 1;
            on_item(CaptureItem::Udp(UdpDatagram {
                time,
                source: SocketAddr::new(ip.source, udp.source_port()),
                destination: SocketAddr::new(ip.destination, udp.destination_port()),
                payload: udp.payload().to_vec(),
            }));
        }
        Err(_) => stats.undecodable += 1,
    }
}
